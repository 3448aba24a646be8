"""The strategy interface."""

from __future__ import annotations

import dataclasses

import numpy as np

from ..envs import BEHAVIOURS


@dataclasses.dataclass(frozen=True)
class Strategy:
  """Training episodes per individual and the post-evaluation's behaviours.

  ``post_episodes`` post-evaluation episodes alternate the behaviours (1, 2, 1, 2, …), so an even count
  covers both equally.
  """

  post_episodes: int = 4
  episodes: int = 1  # training episodes per individual

  def assign(self, rng: np.random.Generator, pairs: int) -> np.ndarray:
    """Behaviour indices (2·pairs + 1, episodes): rows are the interleaved candidates, then the centroid."""
    raise NotImplementedError

  def fitness(self, returns: np.ndarray) -> np.ndarray:
    """One fitness per individual from its episodes' returns (individuals, episodes): their mean (a NaN
    episode makes the fitness NaN, which ranks last)."""
    return returns.mean(axis=1)

  def post_behaviours(self) -> np.ndarray:
    return np.arange(self.post_episodes) % BEHAVIOURS
