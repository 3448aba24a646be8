"""Fitness shaping: centered ranks, NaN-aware (Salimans et al. 2017, as evorobotpy's OpenAI-ES), over every
candidate (the study) or within each behaviour (``es.rank_within``).

Fitness is maximised: the highest fitness gets the highest utility. A NaN fitness (a failed rollout) ranks
below every finite one; ties, NaNs among them, keep their index order (a stable sort).
"""

import numpy as np

from ..config import RANK_WITHIN


def centered_ranks(fitness: np.ndarray) -> np.ndarray:
  """u_i = rank_i/(n − 1) − 0.5 with ranks 0..n−1 ascending, so u spans [−0.5, 0.5]."""
  f = np.asarray(fitness, dtype=np.float64)
  key = np.where(np.isnan(f), -np.inf, f)
  order = np.argsort(key, kind="stable")
  ranks = np.empty(f.size, dtype=np.float64)
  ranks[order] = np.arange(f.size)
  return ranks / (f.size - 1) - 0.5 if f.size > 1 else np.zeros(f.size)


def behaviour_ranks(returns: np.ndarray, behaviours: np.ndarray) -> np.ndarray:
  """Each episode's centered rank among the episodes of the same behaviour, averaged over an individual's
  episodes (individuals, episodes) → (individuals,). Each behaviour then spans the same utilities whatever the
  scale and spread of its returns, so one whose returns vary more across perturbations cannot take over the
  update (the behaviour trade BENCHMARKS.md, "Time to fitness", shows with ranks over every candidate)."""
  u = np.zeros(returns.shape)
  for b in np.unique(behaviours):
    here = behaviours == b
    u[here] = centered_ranks(returns[here])
  return u.mean(axis=1)


def utilities(fitness: np.ndarray, returns: np.ndarray, behaviours: np.ndarray, rank_within: str) -> np.ndarray:
  """The candidates' utilities: centered ranks of their fitness over every candidate (``all``) or
  ``behaviour_ranks`` of their episodes' returns (``behaviour``)."""
  if rank_within == "all":
    return centered_ranks(fitness)
  if rank_within == "behaviour":
    return behaviour_ranks(returns, behaviours)
  raise ValueError(f"unknown es.rank_within {rank_within!r}; valid choices: {', '.join(RANK_WITHIN)}")
