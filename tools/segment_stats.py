"""``python -m tools.segment_stats DIR…``: what each run dir trained in its last segment — a run dir
resumed from a stub (``warpevo-carry stub``) or trained from scratch — as one line: the steps its replications
added, the training seconds (the most any one of them added), steps per training second, seconds per
generation (each replication's) and the mean episode length over each replication's last 20 generations —
of the replications that trained in it ("nothing trained" when none did: a finished condition's stub).
BENCHMARKS.md's table of the study's Hopper conditions side by side is its output for each device call.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass

import numpy as np

from warpevo import resume
from warpevo.log.reader import RunRecord


@dataclass
class Segment:
  steps: int
  seconds: float
  generations: int
  replications: int
  length: float

  def line(self, name: str) -> str:
    if not self.generations:
      return f"{name}: nothing trained"
    return (
      f"{name}: {self.steps / 1e6:.2f}M steps in {self.seconds:.1f} s, {self.steps / self.seconds / 1e3:.1f}k steps/s, "
      f"{self.seconds * self.replications / self.generations:.3f} s/gen, length {self.length:.0f}"
    )


def start(rec: RunRecord) -> tuple[int, float, int]:
  """(steps, training seconds, generation) where the log's segment began: its stub's checkpoint, if the log
  opens with one, else nothing trained."""
  first = next(m for m in rec.messages if m[0] != "/run")
  if first[0] == "/checkpoint":
    return first[2]["steps"], first[2]["wall_time"], first[2]["generation"]
  return 0, 0.0, 0


def segment(run_dir: str) -> Segment:
  recs = list(resume.load(run_dir, who="segment_stats").values())
  steps, seconds, gens = 0, 0.0, 0
  trained = [rec for rec in recs if rec.generations]  # a replication at its budget before the segment adds none
  for rec in trained:
    s0, w0, g0 = start(rec)
    last = rec.generations[-1]
    steps, seconds, gens = steps + last["steps"] - s0, max(seconds, last["wall"]["total"] - w0), gens + last["generation"] - g0
  length = float(np.mean([np.mean([g["length_mean"] for g in rec.generations[-20:]]) for rec in trained])) if trained else 0.0
  return Segment(steps, seconds, gens, len(trained), length)


def main(argv: list[str] | None = None) -> int:
  p = argparse.ArgumentParser(prog="segment_stats", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
  p.add_argument("dirs", nargs="+")
  a = p.parse_args(argv)
  try:
    segs = {d: segment(d) for d in a.dirs}
  except ValueError as e:
    print(f"segment_stats: error: {e}", file=sys.stderr)
    return 2
  for d, s in segs.items():
    print(s.line(d))
  total, longest = sum(s.steps for s in segs.values()), max(s.seconds for s in segs.values())
  pace = f", {total / longest / 1e3:.1f}k steps/s" if longest > 0 else ""
  print(f"all {len(segs)}: {total / 1e6:.1f}M steps in {longest:.1f} s{pace}")
  return 0


if __name__ == "__main__":
  raise SystemExit(main())
