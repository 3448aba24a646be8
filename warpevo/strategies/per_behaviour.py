"""Strategy 1: every individual runs one episode per behaviour; fitness is their mean (the paper sums;
same ranking)."""

from __future__ import annotations

import dataclasses

import numpy as np

from ..envs import BEHAVIOURS
from .base import Strategy


@dataclasses.dataclass(frozen=True)
class PerBehaviour(Strategy):
  episodes: int = BEHAVIOURS

  def assign(self, rng: np.random.Generator, pairs: int) -> np.ndarray:
    return np.tile(np.arange(BEHAVIOURS), (2 * pairs + 1, 1))
