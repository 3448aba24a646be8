"""A run dir carried to another machine as a stub, and what it trained there merged back.

A run that trains in short allocations on machines that keep nothing (a cluster's scratch disk, a rented
GPU) travels there and back each time, and its logs grow with every generation and checkpoint (tens of MB
for a study's replications), while what its future depends on is each replication's last checkpoint (tens
of KB for the Hopper). ``stub`` writes a run dir whose logs hold only each replication's
/run message and last /checkpoint: ``resume=`` continues it exactly as it would the full dir, since a
resume restarts from the last checkpoint and drops what came after it. ``merge`` joins that continuation
(the segment) back onto the full logs: the full log up to the stub's checkpoint, then all the segment
logged after it — the log that resuming the full dir there would have written. ``compact`` rewrites a run dir's logs in
full-size chunks: a segment's generations come back in a third of the bytes.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import struct
from pathlib import Path

from mcap.exceptions import EndOfFile
from mcap.reader import NonSeekingReader

from . import files, resume
from .log.reader import RunRecord
from .log.writer import RunLog, kept_on_resume

SUMMARY = "summary.json"


def new_dir(path: str, who: str) -> Path:
  """``path`` made as a directory to write into: new, or empty; ValueError (naming ``who``) otherwise."""
  out = Path(path)
  if out.exists() and (not out.is_dir() or any(out.iterdir())):
    raise ValueError(f"{who}: {path!r} exists and is not an empty directory")
  out.mkdir(parents=True, exist_ok=True)
  return out


def stub(run_dir: str, out_dir: str) -> list[str]:
  """Writes the stub of ``run_dir`` into the new or empty ``out_dir``; returns the logs written."""
  records = resume.load(run_dir, who="stub")
  out = new_dir(out_dir, "stub")
  written = []
  for rec in records.values():
    last = max(i for i, (topic, _, _) in enumerate(rec.messages) if topic == "/checkpoint")
    path = out / Path(rec.path).name
    log = RunLog(str(path))
    for i, (topic, log_time, data) in enumerate(rec.messages):
      if topic in ("/run", "/summary") or i == last:  # a finished replication's summary: its stub reads as finished
        log.write(topic, data, log_time=log_time)
    log.close()
    written.append(str(path))
  if (Path(run_dir) / SUMMARY).exists():  # a finished run: resuming its stub needs a raised limit, as the run's own
    shutil.copy2(Path(run_dir) / SUMMARY, out / SUMMARY)
  return written


def metadata(path: str) -> list[tuple[str, dict]]:
  """A log's metadata records (versions, resume points), which the reader leaves out — of a log cut short
  (a killed call), those before the cut, as the reader takes its messages."""
  records: list[tuple[str, dict]] = []
  with contextlib.suppress(EndOfFile, struct.error), open(path, "rb") as f:
    for md in NonSeekingReader(f).iter_metadata():
      records.append((md.name, dict(md.metadata)))
  return records


def _rewrite(path: str, messages: list[tuple[str, int, dict]], metadata: list[tuple[str, dict]]) -> str:
  """Writes the messages and metadata records as a log at ``path`` + ".tmp" (64 KB chunks); returns that path."""
  tmp = path + ".tmp"
  log = RunLog(tmp)
  for topic, log_time, data in messages:
    log.write(topic, data, log_time=log_time)
  for name, values in metadata:
    log.metadata(name, values)
  log.close()
  return tmp


def compact(run_dir: str) -> list[tuple[str, int, int]]:
  """Rewrites every log of ``run_dir`` with the same messages and metadata in full-size chunks (training
  closes a chunk every generation, ~650 B a Hopper generation against ~200 B in 64 KB chunks), e.g. before
  a segment travels back; returns (log, bytes before, bytes after)."""
  records = resume.load(run_dir, who="compact")
  sizes = []
  for rec in records.values():
    before = os.path.getsize(rec.path)
    files.replace(_rewrite(rec.path, rec.messages, metadata(rec.path)), rec.path)
    sizes.append((rec.path, before, os.path.getsize(rec.path)))
  return sizes


def continues(full: RunRecord, segment: RunRecord, who: str = "merge", of: str = "this run dir") -> bool:
  """Whether ``segment`` grew from this log's stub; False when ``full`` already holds it (merged before);
  ValueError when it does neither."""
  first, start = segment.checkpoints[0], segment.checkpoints[0]["generation"]
  if full.checkpoints[-1] == first:
    return True
  if full.checkpoints[-1] == segment.checkpoints[-1] and first in full.checkpoints:
    return False
  raise ValueError(
    f"{who}: {segment.path} does not continue {full.path}: its first checkpoint (generation {start}) is not that log's "
    f"last (generation {full.checkpoints[-1]['generation']}); {who} only what a stub of {of} trained"
  )


def merge(segment_dir: str, run_dir: str) -> list[str]:
  """Merges the continued stub ``segment_dir`` into ``run_dir`` (its logs and summary.json); returns the logs
  rewritten. Every log is checked before any is replaced, and each is replaced whole."""
  segments, fulls = resume.load(segment_dir, who="merge"), resume.load(run_dir, who="merge")
  if set(segments) != set(fulls):
    raise ValueError(f"merge: {segment_dir!r} has logs for seeds {sorted(segments)}, {run_dir!r} for seeds {sorted(fulls)}")
  todo = [(fulls[seed], segments[seed]) for seed in sorted(segments) if continues(fulls[seed], segments[seed])]
  written = []
  for full, segment in todo:
    messages = segment.messages
    opened = next(i for i, (topic, _, _) in enumerate(messages) if topic == "/checkpoint")
    run = next(m for m in messages if m[0] == "/run")  # the segment's: it holds the limits the run now runs to
    before = [m for m in kept_on_resume(full.messages, segment.checkpoints[0]["generation"]) if m[0] != "/run"]
    written.append(_rewrite(full.path, [run, *before, *messages[opened + 1 :]], metadata(segment.path)))
  for tmp in written:
    files.replace(tmp, tmp.removesuffix(".tmp"))
  summary = Path(segment_dir) / SUMMARY
  if summary.exists():
    shutil.copy2(summary, Path(run_dir) / (SUMMARY + ".tmp"))
    files.replace(str(Path(run_dir) / (SUMMARY + ".tmp")), str(Path(run_dir) / SUMMARY))
  elif written:
    (Path(run_dir) / SUMMARY).unlink(missing_ok=True)  # extended there and not finished yet
  return [w.removesuffix(".tmp") for w in written]
