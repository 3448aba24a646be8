"""``warpevo-carry``: take a run to a machine that keeps nothing between calls, and its training back.

``warpevo-carry stub RUN_DIR STUB_DIR`` writes a small run dir (each replication's config and last
checkpoint) that ``warpevo-train resume=STUB_DIR`` continues exactly as it would RUN_DIR.
``warpevo-carry merge STUB_DIR RUN_DIR`` joins what the stub trained there back onto RUN_DIR's full logs
(and its summary.json), as if RUN_DIR itself had been resumed. Merging the same stub twice changes nothing.
``warpevo-carry save``/``restore`` keep a run dir in a small state dir that git can hold (``warpevo.state``);
``warpevo-carry progress STATE_DIR…`` says, from their history tables alone, how far each state had got toward
its budget after each saved table, a row per table number (``save --table N`` numbers a table by the study's
save when a condition sits some out).
``warpevo-carry compact RUN_DIR`` rewrites its logs, same messages, in full-size chunks (training closes one
per generation): a third of the bytes for the generations, e.g. before a stub dir travels back.

  warpevo-carry stub runs/h11 .gpu-run/h11            # carry .gpu-run; there: warpevo-train resume=.gpu-run/h11 …
  warpevo-carry compact .gpu-run/h11                   # there, before it comes back
  warpevo-carry merge /path/from/the/device/h11 runs/h11
  warpevo-carry save runs/seg1/hopper_paired_standard study/hopper_paired_standard [--table 21]
  warpevo-carry restore study/hopper_paired_standard runs/study/hopper_paired_standard
  warpevo-carry progress study/hopper_*
"""

from __future__ import annotations

import argparse
import os
import sys

from warpevo import carry, state

COMMANDS = {
  "stub": ("write RUN_DIR's stub into the new or empty STUB_DIR", ("run_dir", "stub_dir")),
  "merge": ("merge what STUB_DIR trained into RUN_DIR", ("stub_dir", "run_dir")),
  "compact": ("rewrite RUN_DIR's logs in full-size chunks", ("run_dir",)),
  "save": ("add what SEGMENT_DIR trained to STATE_DIR (its stub and a history table)", ("segment_dir", "state_dir")),
  "restore": ("write the run dir STATE_DIR holds into the new or empty RUN_DIR", ("state_dir", "run_dir")),
  "progress": ("how far each STATE_DIR got toward its budget after each of its history tables", ("state_dirs",)),
}


def progress_lines(state_dirs: list[str]) -> list[str]:
  """A table (a row per history table, a column per state: the share of its budget trained after it), then a
  line per state on where its last table left it, and the steps all of them still have to train."""
  got = {d.rstrip("/"): state.progress(d) for d in state_dirs}
  names = {d: os.path.basename(d) for d in got}
  tables = sorted({t for p in got.values() for t in p.tables})
  lines = [" ".join(["table", *names.values()])]
  for t in tables:
    cells = (f"{p.fraction(p.tables.index(t)):.1%}" if t in p.tables else "-" for p in got.values())
    lines.append(" ".join([f"{t:<5}", *(f"{c:>{len(names[d])}}" for d, c in zip(got, cells, strict=True))]))
  for d, p in got.items():
    least = min(p.steps[-1].values())
    lines.append(
      f"{d}: {len(p.steps[-1])} replications of {p.budget / 1e6:g}M steps; after {p.tables[-1]}: {p.fraction(-1):.1%}, "
      f"the least trained at {least / 1e6:.2f}M steps, {p.left(-1) / 1e9:.2f}G steps left"
    )
  lines.append(f"all {len(got)}: {sum(p.left(-1) for p in got.values()) / 1e9:.2f}G steps left")
  return lines


def main(argv: list[str] | None = None) -> int:
  p = argparse.ArgumentParser(prog="warpevo-carry", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
  sub = p.add_subparsers(dest="command", required=True)
  for name, (what, args) in COMMANDS.items():
    sp = sub.add_parser(name, help=what)
    for arg in args:
      sp.add_argument(arg, nargs="+" if arg.endswith("s") else None)
    if name == "save":
      sp.add_argument("--table", type=int, help="the history table's number (default: the one after STATE_DIR's last)")
  a = p.parse_args(argv)
  try:
    if a.command == "stub":
      paths = carry.stub(a.run_dir, a.stub_dir)
      print(f"stub of {len(paths)} logs in {a.stub_dir}: {sum(os.path.getsize(x) for x in paths) / 1e6:.2f} MB")
    elif a.command == "compact":
      sizes = carry.compact(a.run_dir)
      print(f"compacted {len(sizes)} logs in {a.run_dir}: {sum(b for _, b, _ in sizes) / 1e6:.2f} MB → {sum(x for _, _, x in sizes) / 1e6:.2f} MB")
    elif a.command == "save":
      table = state.save(a.segment_dir, a.state_dir, a.table)
      print(f"saved {a.segment_dir} into {a.state_dir}: {table}" if table else f"{a.state_dir} holds {a.segment_dir} already: nothing saved")
    elif a.command == "restore":
      paths = state.restore(a.state_dir, a.run_dir)
      print(f"restored {len(paths)} logs into {a.run_dir}")
    elif a.command == "progress":
      print("\n".join(progress_lines(a.state_dirs)))
    else:
      paths = carry.merge(a.stub_dir, a.run_dir)
      print(f"merged {len(paths)} logs into {a.run_dir}" + ("" if paths else " (nothing new: merged before)"))
  except ValueError as e:
    print(f"warpevo-carry: error: {e}", file=sys.stderr)
    return 2
  return 0


if __name__ == "__main__":
  raise SystemExit(main())
