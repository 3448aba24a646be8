"""The progress line a run prints (and logs to train.log) as its replications complete generations."""

from __future__ import annotations

import time

import numpy as np

from .config import done_fraction


def line(gen_stats: list, budget_steps: int, max_generations: int | None, started: float, generation: int, frac0: list[float] | None = None) -> str:
  """One line per step: ``generation`` (the number the line shows; Job.record passes the slowest replication's
  still training), steps against the budget, mean best and best post-evaluation fitness over the replications'
  latest generations, their seconds per generation and the ETA of the run: when the last replication
  reaches its budget or generation limit (whichever is nearer), each at its own pace since ``started``,
  when it was ``frac0`` done (a resumed run; 0 for each by default)."""
  steps = np.array([s["steps"] for _, s in gen_stats], float)
  post = np.array([np.nan if s["best_post_fitness"] in (None, -np.inf) else s["best_post_fitness"] for _, s in gen_stats], float)
  best = np.array([s["best_fitness"] for _, s in gen_stats], float)
  elapsed = time.perf_counter() - started
  eta = 0.0
  for (_, s), f0 in zip(gen_stats, frac0 or [0.0] * len(gen_stats)):
    f = done_fraction(s["steps"], s["generation"], budget_steps, max_generations)
    if f0 < f < 1:
      eta = max(eta, elapsed * (1 - f) / (f - f0))
  post_s = f"{np.nanmean(post):9.2f}" if np.isfinite(post).any() else f"{'-':>9}"
  failed = sum(s["failed"] for _, s in gen_stats)
  bad = (
    f" | failed episodes {failed} (nonfinite {sum(s['reasons']['nonfinite'] for _, s in gen_stats)}, overflow {sum(s['reasons']['overflow'] for _, s in gen_stats)})"
    if failed
    else ""
  )
  ls_limit = sum(s["ls_limit"] for _, s in gen_stats)
  bad += f" | line-search limit in {ls_limit} episodes" if ls_limit else ""
  return f"gen {generation:5d} | steps {_si(steps.mean())}/{_si(budget_steps)} | best {np.nanmean(best):9.2f} | best post {post_s} | {np.mean([s['wall']['generation'] for _, s in gen_stats]):6.3f} s/gen | ETA {eta:6.0f} s{bad}"


def _si(x: float) -> str:
  for unit, scale in (("G", 1e9), ("M", 1e6), ("k", 1e3)):
    if x >= scale:
      return f"{x / scale:.2f}{unit}"
  return f"{x:.0f}"
