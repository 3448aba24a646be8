"""PGPE, policy gradients with parameter-based exploration (Sehnke et al. 2010), with symmetric sampling and
the centre stepped by Adam, as EvoTorch's and evosax's PGPE.

``ask`` draws B perturbations ε_b = σ ⊙ s_b (s_b ~ N(0, I), σ the state's per-parameter std); the 2B
candidates are interleaved ``[θ+ε_0, θ−ε_0, θ+ε_1, …]``. ``tell`` takes their utilities (u⁺_b, u⁻_b; centered
ranks, ``shaping.utilities``, whose mean ū is 0) and computes the paper's two gradients

  g_θ = Σ_b (u⁺_b − u⁻_b)/2 · ε_b / B
  g_σ = Σ_b ((u⁺_b + u⁻_b)/2 − ū) · (ε_b² − σ²)/σ / B

then one Adam step of θ along g_θ (``es.lr``; no weight decay) and σ ← σ + α_σ·g_σ (``es.sigma_lr``, default
0.1), each component kept within ±``MAX_CHANGE`` of its old value (EvoTorch's stdev_max_change) and above
``SIGMA_FLOOR``.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..config import ESConfig
from . import adam
from .sampling import mirrored

SIGMA_LR = 0.1
"""α_σ when ``es.sigma_lr`` is null."""
MAX_CHANGE = 0.2
"""The largest relative change of a component of σ in one step."""
SIGMA_FLOOR = 1e-8


@dataclasses.dataclass
class ESState:
  """Everything PGPE carries between generations (a checkpoint is this state)."""

  theta: np.ndarray  # the centre (nparam,)
  sigma: np.ndarray  # the per-parameter std (nparam,)
  m: np.ndarray  # Adam first moment of the centre
  v: np.ndarray  # Adam second moment
  t: int = 0  # Adam steps taken

  @staticmethod
  def init(theta: np.ndarray, cfg: ESConfig) -> ESState:
    theta = theta.astype(np.float64).copy()
    return ESState(theta=theta, sigma=np.full_like(theta, cfg.sigma), m=np.zeros_like(theta), v=np.zeros_like(theta))


def ask(state: ESState, rng: np.random.Generator, cfg: ESConfig) -> tuple[np.ndarray, np.ndarray]:
  """(ε (B, nparam), candidates (2B, nparam)) with candidates interleaved +, −."""
  eps = state.sigma * rng.standard_normal((cfg.pairs, state.theta.size))
  return eps, mirrored(state.theta, eps)


def tell(state: ESState, eps: np.ndarray, utility: np.ndarray, cfg: ESConfig) -> ESState:
  """The next state (see the module docstring)."""
  plus, minus = utility[0::2], utility[1::2]
  pairs = eps.shape[0]
  g_theta = (plus - minus) / 2 @ eps / pairs
  g_sigma = ((plus + minus) / 2 - utility.mean()) @ ((eps * eps - state.sigma**2) / state.sigma) / pairs
  theta, m, v, t = adam.step(state.theta, state.m, state.v, state.t, -g_theta, cfg)
  lr_sigma = SIGMA_LR if cfg.sigma_lr is None else cfg.sigma_lr
  sigma = np.clip(state.sigma + lr_sigma * g_sigma, (1 - MAX_CHANGE) * state.sigma, (1 + MAX_CHANGE) * state.sigma)
  return ESState(theta=theta, sigma=np.maximum(sigma, SIGMA_FLOOR), m=m, v=v, t=t)
