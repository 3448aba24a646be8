"""SNES, separable natural evolution strategies (Schaul, Glasmachers & Schmidhuber 2011), with mirrored
samples.

``ask`` draws B standard normal s_b; the 2B candidates are interleaved ``[μ+σ⊙s_0, μ−σ⊙s_0, …]``. ``tell``
ranks the candidates by their utilities (only the order counts) and gives the k-th best (k = 1 … λ, λ = 2B)
the paper's utility

  u_k = max(0, ln(λ/2 + 1) − ln k) / Σ_j max(0, ln(λ/2 + 1) − ln j) − 1/λ,

then with each candidate's sample z_k (s_b or −s_b)

  ∇μ = Σ_k u_k z_k,   ∇σ = Σ_k u_k (z_k² − 1),
  μ ← μ + η_μ σ ⊙ ∇μ,   σ ← σ ⊙ exp(η_σ/2 · ∇σ),

η_μ = ``es.lr`` (the paper's 1: conf/es/snes.yaml) and η_σ = ``es.sigma_lr``, by default the paper's
(3 + ln d)/(5√d) for d parameters.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..config import ESConfig
from .sampling import mirrored


@dataclasses.dataclass
class ESState:
  """Everything SNES carries between generations (a checkpoint is this state)."""

  theta: np.ndarray  # the mean μ (nparam,)
  sigma: np.ndarray  # the per-parameter std (nparam,)

  @staticmethod
  def init(theta: np.ndarray, cfg: ESConfig) -> ESState:
    theta = theta.astype(np.float64).copy()
    return ESState(theta=theta, sigma=np.full_like(theta, cfg.sigma))


def ask(state: ESState, rng: np.random.Generator, cfg: ESConfig) -> tuple[np.ndarray, np.ndarray]:
  """(s (B, nparam), candidates (2B, nparam)) with candidates interleaved +, −."""
  s = rng.standard_normal((cfg.pairs, state.theta.size))
  return s, mirrored(state.theta, state.sigma * s)


def rank_utilities(utility: np.ndarray) -> np.ndarray:
  """The paper's utility of each candidate from its rank (1 = the highest `utility`; ties by index)."""
  lam = utility.size
  k = np.empty(lam)
  k[np.argsort(-utility, kind="stable")] = np.arange(1, lam + 1)
  raw = np.maximum(0.0, np.log(lam / 2 + 1) - np.log(k))
  return raw / raw.sum() - 1.0 / lam


def tell(state: ESState, s: np.ndarray, utility: np.ndarray, cfg: ESConfig) -> ESState:
  """The next state (see the module docstring)."""
  u = rank_utilities(utility)
  z = mirrored(np.zeros(s.shape[1]), s)  # each candidate's own sample, ±s as ask drew them
  d = state.theta.size
  eta_sigma = (3 + np.log(d)) / (5 * np.sqrt(d)) if cfg.sigma_lr is None else cfg.sigma_lr
  theta = state.theta + cfg.lr * state.sigma * (u @ z)
  sigma = state.sigma * np.exp(eta_sigma / 2 * (u @ (z * z - 1)))
  return ESState(theta=theta, sigma=sigma)
