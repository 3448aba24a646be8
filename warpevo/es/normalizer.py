"""Observation normaliser as evorobotpy's: running sums with count and sumsq starting at 0.01, the
mean/std refreshed once per generation, the variance floored."""

from __future__ import annotations

import dataclasses

import numpy as np


@dataclasses.dataclass
class Normalizer:
  total: np.ndarray  # Σ obs (nobs,)
  total_sq: np.ndarray  # Σ obs² (nobs,)
  count: float
  var_floor: float = 0.01

  @staticmethod
  def init(nobs: int, var_floor: float = 0.01) -> Normalizer:
    return Normalizer(total=np.zeros(nobs), total_sq=np.full(nobs, 0.01), count=0.01, var_floor=var_floor)

  def add(self, total: np.ndarray, total_sq: np.ndarray, count: float) -> None:
    self.total = self.total + total
    self.total_sq = self.total_sq + total_sq
    self.count = self.count + float(count)

  @property
  def mean(self) -> np.ndarray:
    return self.total / self.count

  @property
  def std(self) -> np.ndarray:
    return np.sqrt(np.maximum(self.total_sq / self.count - self.mean**2, self.var_floor))
