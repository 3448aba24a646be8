"""Antithetic (mirrored) sampling, which every ES of warpevo uses: the candidates come in pairs θ ± δ."""

from __future__ import annotations

import numpy as np


def mirrored(center: np.ndarray, delta: np.ndarray) -> np.ndarray:
  """The 2B candidates ``[c+δ_0, c−δ_0, c+δ_1, …]`` (2B, n) of B perturbations δ (B, n) about c (n,)."""
  candidates = np.empty((2 * delta.shape[0], center.size))
  candidates[0::2] = center + delta
  candidates[1::2] = center - delta
  return candidates
