"""The study's statistics: per-condition mean and population sd of best post-evaluation fitness,
Mann–Whitney U between conditions with an effect size, Fisher's exact test for counts, and the paper's
numbers to compare against."""

from __future__ import annotations

import dataclasses

import numpy as np
from scipy import stats

# docs/protocol.md, "The study's results": (env, network, strategy) → (seeds, mean, population sd or None).
PAPER = {
  ("hopper", "standard", "per_behaviour"): (11, 1137.19, 139.55),
  ("hopper", "standard", "paired"): (11, 1382.38, 192.29),
  ("hopper", "gated", "paired"): (5, 1111.09, 281.62),
  ("ant", "standard", "paired"): (2, 373.06, None),
  ("ant", "gated", "paired"): (2, 75.89, None),
}


@dataclasses.dataclass(frozen=True)
class Summary:
  n: int
  mean: float
  sd: float  # population sd (ddof 0), as the study reported
  median: float
  minimum: float
  maximum: float

  @staticmethod
  def of(values) -> Summary:
    v = np.asarray(values, dtype=float)
    return Summary(v.size, float(v.mean()), float(v.std(ddof=0)), float(np.median(v)), float(v.min()), float(v.max()))


@dataclasses.dataclass(frozen=True)
class Comparison:
  u: float  # Mann–Whitney U of the first group
  p: float  # two-sided p-value
  effect: float  # rank-biserial correlation 2U/(n1·n2) − 1 in [−1, 1]: > 0 when the first group is larger


def fisher(k1: int, n1: int, k2: int, n2: int) -> float:
  """Two-sided p of Fisher's exact test: k1 of n1 against k2 of n2 (e.g. replications stuck below a return)."""
  return float(stats.fisher_exact([[k1, n1 - k1], [k2, n2 - k2]]).pvalue)


def compare(a, b) -> Comparison:
  a, b = np.asarray(a, float), np.asarray(b, float)
  res = stats.mannwhitneyu(a, b, alternative="two-sided")
  return Comparison(float(res.statistic), float(res.pvalue), float(2 * res.statistic / (a.size * b.size) - 1))
