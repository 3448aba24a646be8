"""Trained policies replayed side by side: many policies' episodes in one batch, paired across evaluations.

What the benchmarks (``tools/bench.py``'s solver case), the version comparison (``tools/equivalence.py``)
and ``warpevo-report --behaviours`` share: a run's best policies, and a batch of episodes of them whose
initial conditions are drawn from a fixed seed, so that two evaluations of it (other physics settings,
other package versions) are paired episode by episode.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from . import envs, resume
from .config import Config, from_dict
from .envs.layout import policy_network
from .log.arrays import decode
from .log.reader import RunRecord
from .network import NetworkSpec
from .rollout import Rollout, RolloutResult

Params = tuple[np.ndarray, np.ndarray, np.ndarray]
"""(θ, normaliser mean, normaliser std) of one policy (warpevo.policy.Policy is one with its network)."""


def best_policy(rec: RunRecord) -> tuple[np.ndarray, np.ndarray, np.ndarray, float] | None:
  """(θ, normaliser mean, normaliser std, logged fitness) of a replication's best post-evaluation: the
  summary's, else (a cut run) the last checkpoint's; None before its first post-evaluation."""
  if rec.summary and rec.summary.get("best_post_theta"):
    s = rec.summary
    return decode(s["best_post_theta"]), decode(s["best_post_norm_mean"]), decode(s["best_post_norm_std"]), s["best_post_fitness"]
  for ck in reversed(rec.checkpoints):
    b = ck["best"]["best_post"]
    if "theta" in b:
      return decode(b["theta"]), decode(b["norm_mean"]), decode(b["norm_std"]), b["fitness"]
  return None


def best_policies(run_dir: str) -> tuple[Config, NetworkSpec, list[Params]]:
  """A run's (a run dir's or a dataset file's: warpevo.dataset) config, network and each replication's best
  post-evaluation policy, by seed; replications without one are left out."""
  if run_dir.endswith(".npz"):
    from warpevo import dataset

    records = {rec.run["seed"]: rec for rec in dataset.read(run_dir)[0]}
  else:
    records = resume.load(run_dir)
  cfg = from_dict(next(iter(records.values())).config)
  net = policy_network(envs.spec(cfg.env), cfg.physics, cfg.network)
  best = [policy[:3] for _, rec in sorted(records.items()) if (policy := best_policy(rec)) is not None]
  if not best:
    raise ValueError(f"{run_dir}: no replication has a post-evaluated policy yet")
  return cfg, net, best


@dataclasses.dataclass
class PolicyEpisodes:
  """`episodes` episodes per behaviour of each of P policies, as one batch: world i runs policy[i] under
  behaviour[i] from initial conditions and action noise drawn from a fixed seed."""

  policy: np.ndarray  # (P·2·episodes,) index into the policies
  behaviour: np.ndarray  # (P·2·episodes,) 0 or 1
  args: tuple  # Rollout.upload's positional arguments
  npolicy: int

  @staticmethod
  def build(best: list[Params], episodes: int, seed: int = 0) -> PolicyEpisodes:
    P, E = len(best), 2 * episodes
    n = P * E
    policy = np.repeat(np.arange(P), E)
    behaviour = np.tile(np.repeat([0, 1], episodes), P)
    rng = np.random.default_rng(seed)
    reset_seed, noise_seed = rng.integers(2**31 - 1, size=n), rng.integers(2**31 - 1, size=n)
    theta, mean, std = (np.stack(x) for x in zip(*best, strict=True))
    return PolicyEpisodes(policy, behaviour, (theta[policy], behaviour, reset_seed, noise_seed, policy, mean, std), P)


def evaluate(cfg: Config, best: list[Params], episodes: int, device: str, seed: int = 0) -> tuple[PolicyEpisodes, RolloutResult]:
  """The batch of ``best``'s episodes (``PolicyEpisodes``) run once under ``cfg``'s env and physics."""
  env = envs.spec(cfg.env)
  net = policy_network(env, cfg.physics, cfg.network)
  batch = PolicyEpisodes.build(best, episodes, seed)
  r = Rollout(env, cfg.env, cfg.physics, net, len(batch.policy), device, cfg.rollout, ngroup=batch.npolicy)
  return batch, r.evaluate(*batch.args, action_noise=cfg.network.action_noise)
