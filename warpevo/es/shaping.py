"""Fitness shaping: centered ranks, NaN-aware (Salimans et al. 2017, as evorobotpy's OpenAI-ES).

Fitness is maximised: the highest fitness gets the highest utility. A NaN fitness (a failed rollout) ranks
below every finite one; ties, NaNs among them, keep their index order (a stable sort).
"""

import numpy as np


def centered_ranks(fitness: np.ndarray) -> np.ndarray:
  """u_i = rank_i/(n − 1) − 0.5 with ranks 0..n−1 ascending, so u spans [−0.5, 0.5]."""
  f = np.asarray(fitness, dtype=np.float64)
  key = np.where(np.isnan(f), -np.inf, f)
  order = np.argsort(key, kind="stable")
  ranks = np.empty(f.size, dtype=np.float64)
  ranks[order] = np.arange(f.size)
  return ranks / (f.size - 1) - 0.5
