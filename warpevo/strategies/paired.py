"""Strategy 2: both members of an antithetic pair run one episode of the same behaviour, drawn per pair
from the replication's RNG (so the pair's comparison is fair); the centroid draws its own."""

from __future__ import annotations

import dataclasses

import numpy as np

from ..envs import BEHAVIOURS
from .base import Strategy


@dataclasses.dataclass(frozen=True)
class Paired(Strategy):
  episodes: int = 1

  def assign(self, rng: np.random.Generator, pairs: int) -> np.ndarray:
    per_pair = rng.integers(BEHAVIOURS, size=pairs + 1)
    rows = np.concatenate([np.repeat(per_pair[:pairs], 2), per_pair[pairs:]])
    return rows[:, None]
