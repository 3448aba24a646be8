"""Adam (Kingma & Ba 2015) as the ES family uses it: one ascent step of a parameter vector along a direction."""

from __future__ import annotations

import numpy as np

from ..config import ESConfig


def step(theta: np.ndarray, m: np.ndarray, v: np.ndarray, t: int, direction: np.ndarray, cfg: ESConfig):
  """(θ, m, v, t) after one Adam step along −`direction` (a descent direction: the ES pass −g):
  θ ← θ − a·m/(√v + ε) with a = lr·lr_decay^(t−1)·√(1 − β2^t)/(1 − β1^t)."""
  t = t + 1
  m = cfg.beta1 * m + (1.0 - cfg.beta1) * direction
  v = cfg.beta2 * v + (1.0 - cfg.beta2) * direction * direction
  a = cfg.lr * cfg.lr_decay ** (t - 1) * np.sqrt(1.0 - cfg.beta2**t) / (1.0 - cfg.beta1**t)
  return theta - a * m / (np.sqrt(v) + cfg.epsilon), m, v, t
