"""A long study's state as the repository keeps it: each condition's stub and tables of its generations.

A study that trains over many sessions on machines that keep nothing must keep its state in git, and its logs
are too big for that: ~250 B a generation and ~70 KB a checkpoint per replication (the four Hopper conditions
of issue #7, 20 replications each: 40 MB of logs at 10–20% of their budgets). What its results and its
continuation need is smaller: the stub (each replication's /run message and last checkpoint, ``carry.stub``:
~65 KB a replication, replaced at each save) and its generations' statistics (``HISTORY``: ~75 B a
generation in CSV, ~22 B in xz), one table per saved segment, never rewritten. ``save`` adds a trained segment
to a state dir (``stub/``, ``history/0001.csv.xz``, …); ``progress`` says how far each saved table took it
toward its budget; ``restore`` writes a run dir from it whose logs hold the /run
message, every generation (the tabled fields: the study's statistic in full, the others to six significant
digits; the rest null or empty), the last checkpoint and, of a finished run, each replication's /summary
(as its stub holds them, so the restored run reads as finished):
warpevo-report, warpevo-inspect and warpevo-replay read it, ``resume=`` continues it, and its logs say they
were restored (metadata ``warpevo.restored``).
"""

from __future__ import annotations

import csv
import lzma
import os
import shutil
from dataclasses import dataclass
from pathlib import Path

from . import carry, resume
from .config import at_limit
from .envs import BEHAVIOURS
from .log.writer import RunLog

SCALARS = ("generation", "steps", "fitness_best", "fitness_mean", "post_fitness", "best_post_fitness", "length_mean", "failed")
RETURNS = tuple(f"returns_by_behaviour_{b + 1}" for b in range(BEHAVIOURS))
HISTORY = ("seed", *SCALARS, *RETURNS, "wall_total")
"""The columns of a history table: a /generation message's fields, flattened (``wall_total``: its wall.total)."""
INTEGERS = {"seed", "generation", "steps", "failed"}
EXACT = {"best_post_fitness"}
"""Tabled in full: the study's statistic (the others to six significant digits)."""
TABLE = ".csv.xz"
"""A history table's suffix: CSV, xz-compressed (a device call carries the whole checkout, 64 MiB at most)."""


def _cell(x, exact: bool = False) -> str:
  return "" if x is None else str(x) if isinstance(x, int) or exact else format(x, ".6g")


def _row(seed: int, g: dict) -> list[str]:
  values = (seed, *(g[k] for k in SCALARS), *g["returns_by_behaviour"], g["wall"]["total"])
  return [_cell(x, name in EXACT) for name, x in zip(HISTORY, values, strict=True)]


def _generation(row: dict) -> dict:
  """A /generation message from a history row: the tabled fields, the others null or empty."""
  val = {k: None if v == "" else int(v) if k in INTEGERS else float(v) for k, v in row.items()}
  return {
    **{k: val[k] for k in SCALARS},
    "fitness_centroid": None,
    "best_fitness": None,
    "returns_by_behaviour": [val[k] for k in RETURNS],
    "term_sums": {},
    "reasons": {},
    "wall": {"total": val["wall_total"]},
  }


def _history(state_dir: Path) -> list[Path]:
  return sorted((state_dir / "history").glob("[0-9][0-9][0-9][0-9]" + TABLE))


def _stubs(state_dir: str, who: str) -> dict:
  stub = Path(state_dir) / "stub"
  if not stub.is_dir():
    raise ValueError(f"{who}: {state_dir!r} holds no saved state (stub/ and history/, as warpevo-carry save writes them)")
  return resume.load(str(stub), who=who)


def _rows(table: Path):
  with lzma.open(table, "rt", newline="") as f:
    yield from csv.DictReader(f)


@dataclass
class Progress:
  """How far a state's replications got after each of its history tables: ``steps[k][seed]``, the steps
  seed had trained once ``tables[k]`` was saved (each replication's budget: ``budget``)."""

  budget: int
  tables: list[str]
  steps: list[dict[int, int]]

  def fraction(self, k: int) -> float:
    """The share of the replications' budgets trained after table k (as warpevo-inspect's last line)."""
    return sum(self.steps[k].values()) / (self.budget * len(self.steps[k]))

  def left(self, k: int) -> int:
    """The steps the replications still had to train to their budgets after table k."""
    return sum(max(0, self.budget - s) for s in self.steps[k].values())


def progress(state_dir: str) -> Progress:
  """``state_dir``'s progress toward its budget, table by table (its tables alone: nothing is restored)."""
  state = Path(state_dir)
  stubs = _stubs(state_dir, "progress")
  steps: dict[int, int] = dict.fromkeys(stubs, 0)
  tables, after = [], []
  for table in _history(state):
    for row in _rows(table):
      steps[int(row["seed"])] = int(row["steps"])
    tables.append(table.name.removesuffix(TABLE))
    after.append(dict(steps))
  return Progress(next(iter(stubs.values())).config["budget_steps"], tables, after)


def _number(table: Path) -> int:
  return int(table.name.removesuffix(TABLE))


def _at_limit(rec) -> bool:
  """Whether a replication's last checkpoint has reached the limits its log runs to: a replication at its
  budget trains no more, so a segment that trained its condition's others holds nothing new for it."""
  return at_limit(rec.checkpoints[-1], rec.config)


def save(segment_dir: str, state_dir: str, number: int | None = None) -> str | None:
  """Adds what ``segment_dir`` trained to ``state_dir``: its new generations as history table ``number`` (by
  default the one after its last; a study whose conditions skip saves numbers them by the study's saves) and
  its stub as the state's. The segment continues the state's stub (``carry.stub`` of it, resumed), or, for a
  state not yet begun, is a run trained from scratch. Returns the table written; None when the state already
  holds the segment (nothing written). A replication at its limits may hold nothing new while the others of
  its condition trained on; one short of them must have trained. Every log is checked before anything is
  written; the table and the stub then land by two renames (a crash between them leaves a table without its
  stub, which restore refuses: undo it from git)."""
  state = Path(state_dir)
  tables = _history(state)
  last = _number(tables[-1]) if tables else 0
  segments = resume.load(segment_dir, who="save")
  stub_dir = state / "stub"
  if stub_dir.exists():
    stubs = resume.load(str(stub_dir), who="save")
    if set(stubs) != set(segments):
      raise ValueError(f"save: {segment_dir!r} has logs for seeds {sorted(segments)}, the state {state_dir!r} for seeds {sorted(stubs)}")
    held = {seed: stubs[seed].checkpoints[-1] == segments[seed].checkpoints[-1] for seed in segments}  # saved before
    news = {seed: not held[seed] and carry.continues(stubs[seed], segments[seed], who="save", of="this state") for seed in segments}
    if not any(news.values()):
      return None
    stale = sorted(seed for seed, new in news.items() if not new and not _at_limit(segments[seed]))
    if stale:
      raise ValueError(f"save: {segment_dir!r} holds the state's last generations for seeds {stale} only, and they are short of their limits")
    start = {seed: rec.checkpoints[0]["generation"] for seed, rec in segments.items()}
  else:
    begun = sorted(seed for seed, rec in segments.items() if not rec.generations or rec.generations[0]["generation"] != 1)
    if begun:
      raise ValueError(
        f"save: {state_dir!r} holds no stub, and {segment_dir!r} did not train from scratch (seeds {begun}): save its run dir's first segment first"
      )
    start = dict.fromkeys(segments, 0)
  if number is not None and not last < number <= 9999:
    raise ValueError(f"save: table number {number} is not in {last + 1}–9999 (after {state_dir!r}'s last table, {last:04d})")
  (state / "history").mkdir(parents=True, exist_ok=True)
  table = state / "history" / f"{last + 1 if number is None else number:04d}{TABLE}"
  with lzma.open(str(table) + ".tmp", "wt", newline="") as f:
    w = csv.writer(f, lineterminator="\n")
    w.writerow(HISTORY)
    for seed in sorted(segments):
      w.writerows(_row(seed, g) for g in segments[seed].generations if g["generation"] > start[seed])
  fresh, old = state / "stub.tmp", state / "stub.old"
  shutil.rmtree(fresh, ignore_errors=True)
  carry.stub(segment_dir, str(fresh))
  os.replace(str(table) + ".tmp", table)
  if stub_dir.exists():
    os.replace(stub_dir, old)
  os.replace(fresh, stub_dir)
  shutil.rmtree(old, ignore_errors=True)
  return str(table)


def restore(state_dir: str, run_dir: str) -> list[str]:
  """Writes the run dir that ``state_dir`` holds into the new or empty ``run_dir``; returns its logs."""
  state = Path(state_dir)
  stubs = _stubs(state_dir, "restore")
  rows: dict[int, list[dict]] = {seed: [] for seed in stubs}
  for table in _history(state):
    for row in _rows(table):
      rows.setdefault(int(row.pop("seed")), []).append(row)
  for seed, rec in stubs.items():
    have, last = [int(r["generation"]) for r in rows[seed]], rec.checkpoints[-1]["generation"]
    if have != list(range(1, last + 1)):
      raise ValueError(
        f"restore: {state_dir!r}'s history of seed {seed} is not generations 1–{last} (its stub's checkpoint) but {len(have)} rows: a table is missing or doubled"
      )
  out = carry.new_dir(run_dir, "restore")
  written = []
  for seed, rec in stubs.items():
    (run,) = [m for m in rec.messages if m[0] == "/run"]
    (ck,) = [m for m in rec.messages if m[0] == "/checkpoint"]
    path = out / Path(rec.path).name
    log = RunLog(str(path))
    log.write("/run", run[2], log_time=run[1])
    for row in rows[seed]:
      g = _generation(row)
      log.write("/generation", g, log_time=run[1] + int(g["wall"]["total"] * 1e9))
    log.write("/checkpoint", ck[2], log_time=ck[1])
    for topic, log_time, data in rec.messages:
      if topic == "/summary":  # a finished replication's
        log.write(topic, data, log_time=log_time)
    for name, values in carry.metadata(rec.path):
      log.metadata(name, values)
    log.metadata("warpevo.restored", {"from": state_dir, "fields": ",".join(HISTORY)})
    log.close()
    written.append(str(path))
  summary = state / "stub" / carry.SUMMARY
  if summary.exists():
    shutil.copy2(summary, out / carry.SUMMARY)
  return written
