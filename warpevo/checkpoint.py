"""A replication's state (``replication.ReplicationState``) as a /checkpoint message and back, whole: ES state,
normaliser, RNG state, the individual awaiting post-evaluation, best records and counters, so a run resumed
from a checkpoint continues exactly as it would have. Arrays go through warpevo.log.arrays (no pickle);
shapes and dtypes are checked on the way back."""

from __future__ import annotations

import dataclasses

import numpy as np

from .log.arrays import decode, encode
from .replication import Pending, Record, ReplicationState

_RNG_INTS = ("state", "inc", "has_uint32", "uinteger")


def _unrecord(d: dict, nparam: int, nobs: int) -> Record:
  if "theta" not in d:
    return Record()
  return Record(d["fitness"], decode(d["theta"], (nparam,)), decode(d["norm_mean"], (nobs,)), decode(d["norm_std"], (nobs,)), d["generation"])


def to_message(state: ReplicationState) -> dict:
  s = state.rng.bit_generator.state
  rng = {"bit_generator": s["bit_generator"], "state": s["state"]["state"], "inc": s["state"]["inc"], "has_uint32": s["has_uint32"], "uinteger": s["uinteger"]}
  return {
    "generation": state.generation,
    "steps": state.steps,
    "training": state.training,
    "post_evaluations": state.post_evaluations,
    "failed_in_a_row": state.failed_in_a_row,
    "wall_time": state.wall_time,
    "theta": encode(state.es.theta),
    "es": {f.name: _field(getattr(state.es, f.name)) for f in dataclasses.fields(state.es)},
    "norm_sum": encode(state.norm.total),
    "norm_sumsq": encode(state.norm.total_sq),
    "norm_count": state.norm.count,
    "rng": {k: str(v) if k in _RNG_INTS else v for k, v in rng.items()},  # 128-bit ints: strings in JSON
    "pending": None if state.pending is None else {"theta": encode(state.pending.theta), "generation": state.pending.generation},
    "best": {"best": state.best.encoded(), "best_post": state.best_post.encoded()},
  }


def _field(value):
  return encode(value) if isinstance(value, np.ndarray) else value


def _es(msg: dict, like):
  """The ES state a checkpoint holds, of `like`'s type and shapes; a log before schema v4 (OpenAI-ES) kept
  its Adam state as top-level adam_m, adam_v and adam_t."""
  fields = msg["es"] if "es" in msg else {"theta": msg["theta"], "m": msg["adam_m"], "v": msg["adam_v"], "t": msg["adam_t"]}
  values = {}
  for f in dataclasses.fields(like):
    old = getattr(like, f.name)
    if f.name not in fields:
      raise ValueError(f"checkpoint holds no es.{f.name}: it was written by another ES than {type(like).__module__}")
    values[f.name] = decode(fields[f.name], old.shape) if isinstance(old, np.ndarray) else type(old)(fields[f.name])
  return type(like)(**values)


def from_message(msg: dict, like: ReplicationState) -> ReplicationState:
  """The state a /checkpoint message holds; `like` (a fresh replication's state, same seed and config) gives
  the shapes, the RNG's kind and the ES state's type."""
  nparam, nobs = like.es.theta.size, like.norm.total.size
  r = msg["rng"]
  kind = like.rng.bit_generator.state["bit_generator"]
  if r["bit_generator"] != kind:
    raise ValueError(f"checkpoint RNG {r['bit_generator']!r} is not this run's {kind!r}")
  rng = np.random.default_rng()
  rng.bit_generator.state = {
    "bit_generator": r["bit_generator"],
    "state": {"state": int(r["state"]), "inc": int(r["inc"])},
    "has_uint32": int(r["has_uint32"]),
    "uinteger": int(r["uinteger"]),
  }
  norm = dataclasses.replace(like.norm, total=decode(msg["norm_sum"], (nobs,)), total_sq=decode(msg["norm_sumsq"], (nobs,)), count=msg["norm_count"])
  p = msg["pending"]
  return ReplicationState(
    es=_es(msg, like.es),
    norm=norm,
    rng=rng,
    generation=msg["generation"],
    steps=msg["steps"],
    training=msg["training"],
    pending=None if p is None else Pending(decode(p["theta"], (nparam,)), p["generation"]),
    post_evaluations=msg["post_evaluations"],
    failed_in_a_row=msg.get("failed_in_a_row", 0),  # absent before log schema v3
    best=_unrecord(msg["best"]["best"], nparam, nobs),
    best_post=_unrecord(msg["best"]["best_post"], nparam, nobs),
    wall_time=msg["wall_time"],
  )
