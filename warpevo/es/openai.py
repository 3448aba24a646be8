"""OpenAI-ES (Salimans et al. 2017) as the study ran it in evorobotpy (docs/protocol.md, "OpenAI-ES").

``ask`` draws B antithetic pairs; the 2B candidates are interleaved ``[θ+σε_0, θ−σε_0, θ+σε_1, …]``.
``tell`` takes their utilities u (centered ranks, ``shaping.utilities``), pair weights w_b = u(+b) − u(−b), the gradient
g = Σ_b w_b·ε_b / (2B) (no division by σ), the direction −g + λ·θ (weight decay λ), and one Adam step
θ ← θ − a·m/(√v + ε) with a = lr·lr_decay^(t−1)·√(1 − β2^t)/(1 − β1^t) (lr_decay 1 in the study).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..config import ESConfig
from . import adam
from .sampling import mirrored


@dataclasses.dataclass
class ESState:
  """Everything the ES carries between generations (a checkpoint is this state)."""

  theta: np.ndarray  # the centroid (nparam,)
  m: np.ndarray  # Adam first moment
  v: np.ndarray  # Adam second moment
  t: int = 0  # Adam steps taken

  @staticmethod
  def init(theta: np.ndarray, cfg: ESConfig | None = None) -> ESState:
    """The state at θ (every algorithm's init takes its ESConfig: σ starts there for those that adapt it)."""
    return ESState(theta=theta.astype(np.float64).copy(), m=np.zeros_like(theta, np.float64), v=np.zeros_like(theta, np.float64))


def ask(state: ESState, rng: np.random.Generator, cfg: ESConfig) -> tuple[np.ndarray, np.ndarray]:
  """(eps (B, nparam), candidates (2B, nparam)) with candidates interleaved +, −."""
  eps = rng.standard_normal((cfg.pairs, state.theta.size))
  return eps, mirrored(state.theta, cfg.sigma * eps)


def gradient(eps: np.ndarray, utility: np.ndarray) -> np.ndarray:
  """The ascent direction g from the interleaved candidates' utilities."""
  weights = utility[0::2] - utility[1::2]
  return weights @ eps / utility.size


def tell(state: ESState, eps: np.ndarray, utility: np.ndarray, cfg: ESConfig) -> ESState:
  """The next state after one Adam step along −g + weight_decay·θ."""
  direction = -gradient(eps, utility) + cfg.weight_decay * state.theta
  theta, m, v, t = adam.step(state.theta, state.m, state.v, state.t, direction, cfg)
  return ESState(theta=theta, m=m, v=v, t=t)
