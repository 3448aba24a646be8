"""One replication's generation in its slot of the batch (warpevo.trainer): what it puts in (``prepare``: the
ES's ask and the strategy's behaviours; ``fill``: its slot of the rollout's inputs) and what it takes out
(``consume``: the post-evaluation's record, the ES's tell, the normaliser, the best-so-far records and the
generation's statistics, the log's ``/generation`` message)."""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from . import descriptors
from .envs import BEHAVIOURS, EnvSpec
from .es import shaping
from .replication import SEED_MAX, Pending, Replication
from .rollout import REASONS, RolloutResult


@dataclasses.dataclass
class Proposal:
  """A generation's training episodes: the perturbations, the individuals and their behaviours."""

  eps: np.ndarray  # (pairs, nparam)
  behaviours: np.ndarray  # (individuals, episodes)
  individuals: np.ndarray  # (individuals, nparam): the interleaved candidates, then the centroid


@dataclasses.dataclass
class Batch:
  """What one replication puts into its slot of the batch this generation."""

  proposal: Proposal | None  # None once the replication stopped training
  norm_mean: np.ndarray
  norm_std: np.ndarray
  post: Pending | None


@dataclasses.dataclass(frozen=True)
class Slot:
  """A replication's worlds in the batch: its training episodes lo:mid, its post-evaluation mid:hi."""

  lo: int
  mid: int
  hi: int


def prepare(rep: Replication) -> Batch:
  """rep's next generation: its candidates and their behaviours (none once it stopped training), its
  normaliser and its pending post-evaluation."""
  mean, std = rep.state.norm.mean, rep.state.norm.std
  if not rep.state.training:
    return Batch(None, mean, std, rep.state.pending)
  eps, candidates = rep.algorithm.ask(rep.state.es, rep.state.rng, rep.cfg.es)
  behaviours = rep.strategy.assign(rep.state.rng, rep.cfg.es.pairs)
  individuals = np.vstack([candidates, rep.state.es.theta[None]])
  return Batch(Proposal(eps, behaviours, individuals), mean, std, rep.state.pending)


def fill(x: dict[str, np.ndarray], rep: Replication, slot: Slot, b: Batch) -> None:
  """Writes rep's slot of the inputs x (keyed by Rollout.upload's parameter names) for batch b, drawing its
  episode seeds."""
  E, k, es = rep.strategy.episodes, rep.index, rep.cfg.es
  lo, mid, hi = dataclasses.astuple(slot)
  for key in ("params", "behaviour", "reset_seed", "noise_seed", "collect", "active"):
    x[key][lo:hi] = 0
  x["norm_mean"][k], x["norm_std"][k] = b.norm_mean, b.norm_std
  if b.proposal is not None:
    x["params"][lo:mid] = np.repeat(b.proposal.individuals, E, axis=0)
    x["behaviour"][lo:mid] = b.proposal.behaviours.ravel()
    x["reset_seed"][lo:mid] = rep.state.rng.integers(SEED_MAX, size=rep.ntrain)
    x["noise_seed"][lo:mid] = rep.state.rng.integers(SEED_MAX, size=rep.ntrain)
    if es.normalizer_all:
      x["collect"][lo:mid] = 1
    else:
      x["collect"][lo:mid] = rep.state.rng.random(rep.ntrain) < es.normalizer_fraction
    x["active"][lo:mid] = 1
  if b.post is not None:
    x["params"][mid:hi] = b.post.theta
    x["behaviour"][mid:hi] = rep.strategy.post_behaviours()
    x["reset_seed"][mid:hi] = rep.post_reset_seed
    x["noise_seed"][mid:hi] = rep.post_noise_seed
    x["active"][mid:hi] = 1


def _post_evaluated(rep: Replication, env: EnvSpec, slot: Slot, b: Batch, res: RolloutResult, returns: np.ndarray) -> tuple[float | None, list[dict] | None]:
  """Records batch b's post-evaluation, if it ran one, in rep's best-so-far; returns its fitness and its
  behaviour summary (None, None without one)."""
  if b.post is None:
    return None, None
  mid, hi = slot.mid, slot.hi
  described = descriptors.describe(res.descriptors[mid:hi], res.lengths[mid:hi], res.reasons[mid:hi])
  post_behaviours = descriptors.summary(env.classes, rep.strategy.post_behaviours(), described)
  post_fitness = float(returns[mid:hi].mean())
  rep.state.best_post.offer(post_fitness, b.post.theta, b.norm_mean, b.norm_std, b.post.generation)
  rep.state.pending = None
  rep.state.post_evaluations += 1
  return post_fitness, post_behaviours


def consume(rep: Replication, env: EnvSpec, slot: Slot, b: Batch, res: RolloutResult, collected: np.ndarray, wall_rollout: float) -> dict | None:
  """Takes rep's generation out of the batch's results: its post-evaluation, its ES step (the candidates
  ranked, the normaliser fed from the ``collected`` training worlds), the individual its next
  post-evaluation runs; returns the generation's statistics (None when it trained none)."""
  t0 = time.perf_counter()
  lo, mid, hi = dataclasses.astuple(slot)
  returns = np.where(res.failed, np.nan, res.returns)
  rep.state.steps += int(res.lengths[lo:hi].sum())
  post_fitness, post_behaviours = _post_evaluated(rep, env, slot, b, res, returns)
  p = b.proposal
  if p is None:
    rep.state.wall_time = time.perf_counter() - rep.started
    return None
  ep_returns = returns[lo:mid].reshape(rep.individuals, rep.strategy.episodes)
  fitness = rep.strategy.fitness(ep_returns)
  cand, centroid_f = fitness[:-1], fitness[-1]
  es_step = bool(np.isfinite(cand).any())  # no candidate with a finite fitness (failed episodes): nothing to rank
  rep.state.failed_in_a_row = 0 if es_step else rep.state.failed_in_a_row + 1
  if es_step:
    utility = shaping.utilities(cand, ep_returns[:-1], p.behaviours[:-1], rep.cfg.es.rank_within)
    rep.state.es = rep.algorithm.tell(rep.state.es, p.eps, utility, rep.cfg.es)
    rep.state.norm.add(res.obs_sum[lo:mid][collected].sum(0), res.obs_sumsq[lo:mid][collected].sum(0), res.obs_count[lo:mid][collected].sum())
  rep.state.generation += 1
  best_i = int(np.nanargmax(cand)) if es_step else 0
  best_f = cand[best_i]
  # The post-evaluation candidate: the better of the centroid and the best sample (NaN loses).
  use_centroid = np.isfinite(centroid_f) and not (best_f > centroid_f)
  chosen = p.individuals[-1] if use_centroid else p.individuals[best_i]
  chosen_f = centroid_f if use_centroid else best_f
  rep.state.best.offer(chosen_f, chosen, b.norm_mean, b.norm_std, rep.state.generation)
  rep.state.pending = Pending(chosen.copy(), rep.state.generation)
  if rep.out_of_budget():
    rep.state.training = False
  previous, rep.state.wall_time = rep.state.wall_time, time.perf_counter() - rep.started
  stats = _statistics(rep, env, slot, p, res, returns, cand, (best_f, centroid_f, post_fitness), post_behaviours, es_step)
  stats["wall"] = {"generation": rep.state.wall_time - previous, "rollout": wall_rollout, "es": time.perf_counter() - t0, "total": rep.state.wall_time}
  return stats


def _statistics(
  rep: Replication,
  env: EnvSpec,
  slot: Slot,
  p: Proposal,
  res: RolloutResult,
  returns: np.ndarray,
  cand: np.ndarray,
  fitnesses: tuple[float, float, float | None],
  post_behaviours: list[dict] | None,
  es_step: bool,
) -> dict:
  """The generation's statistics (the log's /generation message, less its wall clocks): over rep's training
  worlds, and ``fitnesses`` = (the best candidate's, the centroid's, the post-evaluation's or None)."""
  lo, mid = slot.lo, slot.mid
  best_f, centroid_f, post_fitness = fitnesses
  behaviours = p.behaviours.ravel()
  train_returns = returns[lo:mid]
  reasons = res.reasons[lo:mid]
  return {
    "generation": rep.state.generation,
    "steps": rep.state.steps,
    "fitness_best": float(best_f),
    "fitness_mean": float(np.nanmean(cand)) if es_step else None,
    "fitness_centroid": float(centroid_f),
    "post_fitness": post_fitness,
    "post_behaviours": post_behaviours,
    "best_fitness": rep.state.best.fitness,
    "best_post_fitness": rep.state.best_post.fitness,
    "returns_by_behaviour": [
      float(np.nanmean(train_returns[behaviours == i])) if np.isfinite(train_returns[behaviours == i]).any() else None for i in range(BEHAVIOURS)
    ],
    "term_sums": {name: float(res.term_sums[lo:mid, j].mean()) for j, name in enumerate(env.terms)},
    "length_mean": float(res.lengths[lo:mid].mean()),
    "reasons": {name: int(np.sum(reasons == i)) for i, name in enumerate(REASONS) if i > 0},
    "failed": int(res.failed[lo:mid].sum()),
    "es_step": es_step,
    "failed_in_a_row": rep.state.failed_in_a_row,
    "ls_limit": int(res.ls_limit[lo:mid].sum()),
  }
