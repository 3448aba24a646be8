"""Reads a replication's MCAP log, also one cut short by a crash (streamed in file order, so every
complete chunk before the cut is read; the seeking reader would need the summary section at the end)."""

from __future__ import annotations

import dataclasses
import json
import struct
import warnings

import numpy as np
from mcap.exceptions import EndOfFile, InvalidMagic
from mcap.reader import NonSeekingReader

from ..envs import BEHAVIOURS
from . import schemas


@dataclasses.dataclass
class RunRecord:
  path: str
  run: dict | None = None
  generations: list[dict] = dataclasses.field(default_factory=list)
  checkpoints: list[dict] = dataclasses.field(default_factory=list)
  summary: dict | None = None
  rollouts: list[dict] = dataclasses.field(default_factory=list)
  counts: dict[str, int] = dataclasses.field(default_factory=dict)
  schemas: dict[str, str] = dataclasses.field(default_factory=dict)
  truncated: str | None = None  # why reading stopped early, if it did
  messages: list[tuple[str, int, dict]] = dataclasses.field(default_factory=list)  # (topic, log time, data) of every channel warpevo writes, file order

  @property
  def complete(self) -> bool:
    return self.summary is not None and self.truncated is None

  @property
  def config(self) -> dict:
    return self.run["config"] if self.run else {}

  @property
  def best_post_fitness(self) -> float | None:
    """The best post-evaluation fitness the log holds: the summary's, else the larger of the last
    generation's and the last checkpoint's — a replication's final post-evaluation runs after its last
    generation, so only its checkpoint and summary carry it; None before any post-evaluation."""
    if self.summary is not None:
      return self.summary["best_post_fitness"]
    last_generation = self.generations[-1]["best_post_fitness"] if self.generations else None
    last_checkpoint = self.checkpoints[-1]["best"]["best_post"]["fitness"] if self.checkpoints else None
    seen = [x for x in (last_generation, last_checkpoint) if x is not None]  # the writer logs -inf as null
    return max(seen) if seen else None

  def at_steps(self, steps: int) -> RunRecord | None:
    """The record as it stood at ``steps``: its generations up to them, no checkpoint, summary or episodes
    (those hold the latest); None if it has not got there."""
    if not self.generations or self.generations[-1]["steps"] < steps:
      return None
    kept = [g for g in self.generations if g["steps"] <= steps]
    return dataclasses.replace(self, generations=kept, checkpoints=[], summary=None, rollouts=[], messages=[])

  @staticmethod
  def at_steps_note(steps: int) -> str:
    """The sentence a report or listing of records cut by `at_steps` states its cut with."""
    return f"As at {steps} steps: each replication's generations after its first {steps} steps left out."

  def returns_by_behaviour(self, window: int) -> list[float]:
    """The training episodes' mean return per commanded behaviour over the last `window` generations: which
    behaviours a replication has learned (a failed episode's NaN is left out; NaN where none ran)."""
    r = np.array([g["returns_by_behaviour"] for g in self.generations[-window:]], float).reshape(-1, BEHAVIOURS)
    with warnings.catch_warnings():
      warnings.simplefilter("ignore", RuntimeWarning)  # a behaviour no episode ran in the window: NaN
      return np.nanmean(r, axis=0).tolist()


_SLOTS = {"/run": "run", "/summary": "summary"}
_LISTS = {"/generation": "generations", "/checkpoint": "checkpoints", "/rollout": "rollouts"}


class Unreadable(Exception):
  """A message this warpevo cannot read: reading stops before it, with its reason as ``truncated``."""


def _decode(topic: str, schema, data: bytes, n: int):
  """Message n of ``topic`` decoded and checked against its schema; Unreadable saying why not."""
  if topic == schemas.FOXGLOVE_TOPIC:
    return json.loads(data)
  problem = schemas.schema_problem(topic, schema.name) if schema is not None else f"channel {topic} has no schema"
  if problem:
    raise Unreadable(problem)
  try:
    decoded = json.loads(data)
  except ValueError:
    raise Unreadable(f"{topic} message {n} is not JSON") from None
  problem = schemas.message_problem(topic, decoded)
  if problem:
    raise Unreadable(f"{topic} message {n} is malformed: {problem}")
  return decoded


def read(path: str) -> RunRecord:
  """The log's messages up to its end, or up to the first that cannot be read (``truncated`` says why:
  a cut file, not MCAP, another or newer schema, a malformed message); never raises on its content."""
  rec = RunRecord(path=path)
  with open(path, "rb") as f:
    reader = NonSeekingReader(f, validate_crcs=True)
    try:
      for schema, channel, message in reader.iter_messages(log_time_order=False):
        topic = channel.topic
        rec.counts[topic] = rec.counts.get(topic, 0) + 1
        if schema is not None:
          rec.schemas[topic] = schema.name
        if topic not in schemas.CHANNELS and topic != schemas.FOXGLOVE_TOPIC:
          continue
        data = _decode(topic, schema, message.data, rec.counts[topic])
        rec.messages.append((topic, message.log_time, data))
        if topic in _SLOTS:
          setattr(rec, _SLOTS[topic], data)
        elif topic in _LISTS:
          getattr(rec, _LISTS[topic]).append(data)
    except Unreadable as e:
      rec.truncated = str(e)
    except InvalidMagic:
      rec.truncated = "not an MCAP file: bad magic bytes"
    except (EndOfFile, struct.error):  # a cut file ends inside a record
      rec.truncated = "the file ends inside a record: cut short"
    except Exception as e:
      rec.truncated = f"{type(e).__name__}: {e}"
  if rec.run is None and rec.truncated is None:
    rec.truncated = "no /run message: not a warpevo log"
  return rec
