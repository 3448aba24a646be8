"""Separable CMA-ES (Ros & Hansen 2008): CMA-ES with a diagonal covariance, whose learning rates are scaled
by (n + 2)/3, with mirrored samples; the full covariance is out of reach at warpevo's parameter counts (a
Hopper network has ~1000).

``ask`` draws B standard normal z_b; with y_b = √C ⊙ z_b the 2B candidates are interleaved
``[m+σy_0, m−σy_0, …]``. ``tell`` orders them by utility (only the order counts; best first), takes the μ = λ/2
best (λ = 2B) with weights w_i ∝ ln(μ + ½) − ln i (Σ w = 1, μ_eff = 1/Σ w²) and, from Hansen's tutorial
(arXiv:1604.00772, Table 1 and eqs. 41–47) with C diagonal:

  ⟨y⟩ = Σ w_i y_i,  ⟨z⟩ = Σ w_i z_i,  m ← m + σ⟨y⟩
  p_σ ← (1 − c_σ) p_σ + √(c_σ(2 − c_σ)μ_eff) ⟨z⟩,  σ ← σ exp(c_σ/d_σ (‖p_σ‖/E‖N(0, I)‖ − 1))
  h_σ = [‖p_σ‖/√(1 − (1 − c_σ)^(2(t+1))) < (1.4 + 2/(n + 1)) E‖N(0, I)‖]
  p_c ← (1 − c_c) p_c + h_σ √(c_c(2 − c_c)μ_eff) ⟨y⟩
  C ← (1 − c₁ − c_μ) C + c₁ (p_c² + (1 − h_σ) c_c(2 − c_c) C) + c_μ Σ w_i y_i²

with c_σ = (μ_eff + 2)/(n + μ_eff + 5), d_σ = 1 + 2 max(0, √((μ_eff − 1)/(n + 1)) − 1) + c_σ,
c_c = (4 + μ_eff/n)/(n + 4 + 2μ_eff/n), c₁ = 2/((n + 1.3)² + μ_eff)·(n + 2)/3 and
c_μ = min(1 − c₁, 2(μ_eff − 2 + 1/μ_eff)/((n + 2)² + μ_eff)·(n + 2)/3). σ starts at ``es.sigma``; the
Adam settings and ``es.lr`` are not used.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..config import ESConfig
from .sampling import mirrored


@dataclasses.dataclass
class ESState:
  """Everything sep-CMA-ES carries between generations (a checkpoint is this state)."""

  theta: np.ndarray  # the mean m (nparam,)
  sigma: float  # the global step size
  c: np.ndarray  # the covariance's diagonal (nparam,)
  p_sigma: np.ndarray  # the step-size evolution path
  p_c: np.ndarray  # the covariance evolution path
  t: int = 0  # generations told

  @staticmethod
  def init(theta: np.ndarray, cfg: ESConfig) -> ESState:
    theta = theta.astype(np.float64).copy()
    return ESState(theta=theta, sigma=float(cfg.sigma), c=np.ones_like(theta), p_sigma=np.zeros_like(theta), p_c=np.zeros_like(theta))


@dataclasses.dataclass(frozen=True)
class Constants:
  """The strategy's constants for n parameters and λ candidates (the module docstring's)."""

  weights: np.ndarray
  mu_eff: float
  c_sigma: float
  d_sigma: float
  c_c: float
  c_1: float
  c_mu: float
  chi_n: float  # E‖N(0, I)‖

  @staticmethod
  def of(n: int, lam: int) -> Constants:
    mu = lam // 2
    w = np.log(mu + 0.5) - np.log(np.arange(1, mu + 1))
    w /= w.sum()
    mu_eff = 1.0 / float(np.sum(w * w))
    c_sigma = (mu_eff + 2) / (n + mu_eff + 5)
    d_sigma = 1 + 2 * max(0.0, np.sqrt((mu_eff - 1) / (n + 1)) - 1) + c_sigma
    c_c = (4 + mu_eff / n) / (n + 4 + 2 * mu_eff / n)
    sep = (n + 2) / 3
    c_1 = 2 / ((n + 1.3) ** 2 + mu_eff) * sep
    c_mu = min(1 - c_1, 2 * (mu_eff - 2 + 1 / mu_eff) / ((n + 2) ** 2 + mu_eff) * sep)
    chi_n = np.sqrt(n) * (1 - 1 / (4 * n) + 1 / (21 * n * n))
    return Constants(w, mu_eff, c_sigma, d_sigma, c_c, c_1, c_mu, float(chi_n))


def ask(state: ESState, rng: np.random.Generator, cfg: ESConfig) -> tuple[np.ndarray, np.ndarray]:
  """(z (B, nparam), candidates (2B, nparam)) with candidates interleaved +, −."""
  z = rng.standard_normal((cfg.pairs, state.theta.size))
  return z, mirrored(state.theta, state.sigma * np.sqrt(state.c) * z)


def tell(state: ESState, z: np.ndarray, utility: np.ndarray, cfg: ESConfig) -> ESState:
  """The next state (see the module docstring)."""
  n, lam = state.theta.size, utility.size
  k = Constants.of(n, lam)
  zs = mirrored(np.zeros(n), z)  # each candidate's own sample, ±z as ask drew them
  best = np.argsort(-utility, kind="stable")[: k.weights.size]
  z_sel = zs[best]
  y_sel = np.sqrt(state.c) * z_sel
  y_w, z_w = k.weights @ y_sel, k.weights @ z_sel
  theta = state.theta + state.sigma * y_w
  p_sigma = (1 - k.c_sigma) * state.p_sigma + np.sqrt(k.c_sigma * (2 - k.c_sigma) * k.mu_eff) * z_w
  norm = float(np.linalg.norm(p_sigma))
  sigma = state.sigma * float(np.exp(k.c_sigma / k.d_sigma * (norm / k.chi_n - 1)))
  h_sigma = float(norm / np.sqrt(1 - (1 - k.c_sigma) ** (2 * (state.t + 1))) < (1.4 + 2 / (n + 1)) * k.chi_n)
  p_c = (1 - k.c_c) * state.p_c + h_sigma * np.sqrt(k.c_c * (2 - k.c_c) * k.mu_eff) * y_w
  c = (1 - k.c_1 - k.c_mu) * state.c + k.c_1 * (p_c * p_c + (1 - h_sigma) * k.c_c * (2 - k.c_c) * state.c) + k.c_mu * (k.weights @ (y_sel * y_sel))
  return ESState(theta=theta, sigma=sigma, c=c, p_sigma=p_sigma, p_c=p_c, t=state.t + 1)
