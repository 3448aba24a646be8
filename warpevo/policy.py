"""``warpevo.Policy``: one trained controller in numpy, to run outside warpevo (another simulator, a robot).

A policy is the network's parameter vector θ (layout: warpevo.network), the observation normaliser it was
trained with (mean, std) and the network's shape. Its input is the robot's observation (as
kernels.observation computes it) followed by the behaviour inputs, which ``act`` appends for the behaviour
asked; its output, the actions in [-1, 1], is what the rollout feeds the actuators (noise-free).

``Policy.load`` reads a run log (its replication's best post-evaluated policy) or a file ``save`` (and
``warpevo-export``) wrote: an ``.npz`` of plain arrays, loadable with ``np.load(path, allow_pickle=False)``.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from . import envs
from .config import from_dict
from .envs import BEHAVIOUR_VALUE, BEHAVIOURS
from .envs.layout import policy_network
from .log.reader import read
from .network import NetworkSpec
from .policies import best_policy

SHAPE = ("nin", "nhidden", "nout", "ngated")  # the network's shape, as an exported file stores it


@dataclasses.dataclass(frozen=True)
class Policy:
  env: str  # the robot it was trained on (warpevo.envs)
  net: NetworkSpec
  theta: np.ndarray  # (net.nparam,)
  norm_mean: np.ndarray  # (net.nin,) the observation normaliser
  norm_std: np.ndarray  # (net.nin,)
  fitness: float = math.nan  # its post-evaluation fitness, as logged

  @property
  def obs_size(self) -> int:
    """The length of the robot's observation ``act`` takes (the network's input less the behaviour inputs)."""
    return self.net.nin - BEHAVIOURS

  def act(self, obs: np.ndarray, behaviour: int) -> np.ndarray:
    """The actions (..., net.nout) in [-1, 1] for raw observations ``obs`` (..., obs_size) under
    ``behaviour`` 1 or 2 (numbered as in configs and logs)."""
    obs = np.asarray(obs, dtype=float)
    if obs.shape[-1] != self.obs_size:
      raise ValueError(f"observation of length {obs.shape[-1]}; this {self.env} policy takes {self.obs_size}")
    if behaviour not in range(1, BEHAVIOURS + 1):
      raise ValueError(f"behaviour {behaviour!r}; valid choices: {', '.join(map(str, range(1, BEHAVIOURS + 1)))}")
    inputs = np.zeros((*obs.shape[:-1], BEHAVIOURS))
    inputs[..., behaviour - 1] = BEHAVIOUR_VALUE
    return self.net.forward(self.theta, np.concatenate([obs, inputs], axis=-1), self.norm_mean, self.norm_std)

  @staticmethod
  def load(path: str) -> Policy:
    """From a run log (``seed_<seed>.mcap``: its best post-evaluated policy) or an exported ``.npz``."""
    if str(path).endswith(".npz"):
      with np.load(path, allow_pickle=False) as f:
        net = NetworkSpec(**{k: int(f[k]) for k in SHAPE})
        return Policy(str(f["env"]), net, f["theta"], f["norm_mean"], f["norm_std"], float(f["fitness"]))
    rec = read(str(path))
    if rec.run is None:
      raise ValueError(f"{str(path)!r} is not a readable warpevo run log ({rec.truncated})")
    best = best_policy(rec)
    if best is None:
      raise ValueError(f"{str(path)!r} holds no post-evaluated policy yet")
    cfg = from_dict(rec.run["config"])
    net = policy_network(envs.spec(cfg.env), cfg.physics, cfg.network)  # as training built it
    if (net.nin, net.nparam) != (rec.run["nobs"], rec.run["nparam"]):
      raise ValueError(f"{str(path)!r} logs a {rec.run['nobs']}-input, {rec.run['nparam']}-parameter network; its config builds {net.nin}, {net.nparam}")
    theta, mean, std, fitness = best
    return Policy(cfg.env.name, net, theta, mean, std, float(fitness))

  def save(self, path: str) -> None:
    """An ``.npz`` of plain arrays (no pickle): env, theta, norm_mean, norm_std, fitness and the shape."""
    shape = {k: getattr(self.net, k) for k in SHAPE}
    np.savez(path, env=self.env, theta=self.theta, norm_mean=self.norm_mean, norm_std=self.norm_std, fitness=self.fitness, **shape)
