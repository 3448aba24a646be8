"""A replication's state as a /checkpoint message and back: everything its future depends on (ES state,
normaliser, RNG state, the individual awaiting post-evaluation, best records, counters), so a run resumed
from a checkpoint continues exactly as it would have. Arrays go through warpevo.log.arrays (no pickle);
shapes and dtypes are checked on the way back."""

from __future__ import annotations

import time

from .es.openai import ESState
from .log.arrays import decode, encode
from .trainer import Pending, Record, Replication

_RNG_INTS = ("state", "inc", "has_uint32", "uinteger")


def _unrecord(d: dict, nparam: int, nobs: int) -> Record:
  if "theta" not in d:
    return Record()
  return Record(d["fitness"], decode(d["theta"], (nparam,)), decode(d["norm_mean"], (nobs,)), decode(d["norm_std"], (nobs,)), d["generation"])


def to_message(rep: Replication) -> dict:
  s = rep.rng.bit_generator.state
  rng = {"bit_generator": s["bit_generator"], "state": s["state"]["state"], "inc": s["state"]["inc"], "has_uint32": s["has_uint32"], "uinteger": s["uinteger"]}
  return {
    "generation": rep.generation,
    "steps": rep.steps,
    "training": rep.training,
    "post_evaluations": rep.post_evaluations,
    "failed_in_a_row": rep.failed_in_a_row,
    "wall_time": rep.wall_time,
    "theta": encode(rep.es.theta),
    "adam_m": encode(rep.es.m),
    "adam_v": encode(rep.es.v),
    "adam_t": rep.es.t,
    "norm_sum": encode(rep.norm.total),
    "norm_sumsq": encode(rep.norm.total_sq),
    "norm_count": rep.norm.count,
    "rng": {k: str(v) if k in _RNG_INTS else v for k, v in rng.items()},  # 128-bit ints: strings in JSON
    "pending": None if rep.pending is None else {"theta": encode(rep.pending.theta), "generation": rep.pending.generation},
    "best": {"best": rep.best.encoded(), "best_post": rep.best_post.encoded()},
  }


def restore(rep: Replication, msg: dict) -> None:
  """Puts a /checkpoint message's state into a freshly built replication (same seed and config)."""
  nparam, nobs = rep.es.theta.size, rep.norm.total.size
  rep.generation, rep.steps, rep.training = msg["generation"], msg["steps"], msg["training"]
  rep.post_evaluations, rep.wall_time = msg["post_evaluations"], msg["wall_time"]
  rep.failed_in_a_row = msg.get("failed_in_a_row", 0)  # absent before log schema v3
  rep.started = time.perf_counter() - rep.wall_time
  rep.es = ESState(decode(msg["theta"], (nparam,)), decode(msg["adam_m"], (nparam,)), decode(msg["adam_v"], (nparam,)), msg["adam_t"])
  rep.norm.total, rep.norm.total_sq, rep.norm.count = decode(msg["norm_sum"], (nobs,)), decode(msg["norm_sumsq"], (nobs,)), msg["norm_count"]
  r = msg["rng"]
  if r["bit_generator"] != rep.rng.bit_generator.state["bit_generator"]:
    raise ValueError(f"checkpoint RNG {r['bit_generator']!r} is not this run's {rep.rng.bit_generator.state['bit_generator']!r}")
  rep.rng.bit_generator.state = {
    "bit_generator": r["bit_generator"],
    "state": {"state": int(r["state"]), "inc": int(r["inc"])},
    "has_uint32": int(r["has_uint32"]),
    "uinteger": int(r["uinteger"]),
  }
  p = msg["pending"]
  rep.pending = None if p is None else Pending(decode(p["theta"], (nparam,)), p["generation"])
  rep.best = _unrecord(msg["best"]["best"], nparam, nobs)
  rep.best_post = _unrecord(msg["best"]["best_post"], nparam, nobs)
