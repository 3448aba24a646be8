"""What a trained policy does with its two behaviour inputs.

- Behaviour-differentiation matrix M (2 × 2): M[c, r] = mean return under behaviour r's reward of the
  episodes commanded behaviour c (one episode yields every reward, since each term is summed separately).
  Differentiation score = mean over r of (M[r, r] − M[other, r]): how much more of each behaviour's reward
  the policy earns when that behaviour is commanded. ~0: one behaviour for both commands.
- Modularity: per hidden unit, mean |activation| under each behaviour (and, gated network, mean gate
  value); separation = mean over units of |u1 − u2| / (u1 + u2): 0 when every unit serves both behaviours
  alike, 1 when each unit serves one behaviour only.
"""

from __future__ import annotations

import numpy as np

from .envs import BEHAVIOURS
from .network import NetworkSpec


def behaviour_matrix(term_sums: np.ndarray, commanded: np.ndarray, weights: np.ndarray) -> np.ndarray:
  """term_sums (episodes, nterm), commanded (episodes,), weights (behaviours, nterm) → M (2, 2)."""
  returns = term_sums @ weights.T  # (episodes, reward behaviour)
  return np.stack([returns[commanded == c].mean(0) for c in range(BEHAVIOURS)])


def differentiation(m: np.ndarray) -> float:
  return float(np.mean([m[r, r] - m[1 - r, r] for r in range(BEHAVIOURS)]))


def unit_usage(net: NetworkSpec, theta: np.ndarray, mean: np.ndarray, std: np.ndarray, obs_by_behaviour: list[np.ndarray]) -> dict[str, np.ndarray]:
  """``activation`` (nhidden, 2): mean |a| per unit and behaviour; ``gate`` (ngated, 2) for gated networks."""
  act, gate = [], []
  half = net.nhidden // 2
  w1, b1, _, _ = net.unpack(theta)
  for obs in obs_by_behaviour:
    x = np.clip((obs - mean) / std, -5.0, 5.0)
    act.append(np.abs(net.hidden(theta, x)).mean(0))
    if net.ngated:
      n = x @ w1.T + b1
      gate.append((1.0 / (1.0 + np.exp(-n[:, half : half + net.ngated]))).mean(0))
  out = {"activation": np.stack(act, 1)}
  if net.ngated:
    out["gate"] = np.stack(gate, 1)
  return out


def separation(usage: np.ndarray) -> float:
  """usage (units, 2) → mean |u1 − u2| / (u1 + u2) over units that are used at all."""
  total = usage.sum(1)
  used = total > 1e-9
  return float(np.mean(np.abs(usage[used, 0] - usage[used, 1]) / total[used])) if used.any() else 0.0
