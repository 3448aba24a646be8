"""``warpevo-carry``: take a run to a machine that keeps nothing between calls, and its training back.

``warpevo-carry stub RUN_DIR STUB_DIR`` writes a small run dir (each replication's config and last
checkpoint) that ``warpevo-train resume=STUB_DIR`` continues exactly as it would RUN_DIR.
``warpevo-carry merge STUB_DIR RUN_DIR`` joins what the stub trained there back onto RUN_DIR's full logs
(and its summary.json), as if RUN_DIR itself had been resumed. Merging the same stub twice changes nothing.
``warpevo-carry compact RUN_DIR`` rewrites its logs, same messages, in full-size chunks (training closes one
per generation): a third of the bytes for the generations, e.g. before a stub dir travels back.

  warpevo-carry stub runs/h11 .gpu-run/h11            # carry .gpu-run; there: warpevo-train resume=.gpu-run/h11 …
  warpevo-carry compact .gpu-run/h11                   # there, before it comes back
  warpevo-carry merge /path/from/the/device/h11 runs/h11
  warpevo-carry save runs/seg1/hopper_paired_standard study/hopper_paired_standard
  warpevo-carry restore study/hopper_paired_standard runs/study/hopper_paired_standard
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
}


def main(argv: list[str] | None = None) -> int:
  p = argparse.ArgumentParser(prog="warpevo-carry", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
  sub = p.add_subparsers(dest="command", required=True)
  for name, (what, args) in COMMANDS.items():
    sp = sub.add_parser(name, help=what)
    for arg in args:
      sp.add_argument(arg)
  a = p.parse_args(argv)
  try:
    if a.command == "stub":
      paths = carry.stub(a.run_dir, a.stub_dir)
      print(f"stub of {len(paths)} logs in {a.stub_dir}: {sum(os.path.getsize(x) for x in paths) / 1e6:.2f} MB")
    elif a.command == "compact":
      sizes = carry.compact(a.run_dir)
      print(f"compacted {len(sizes)} logs in {a.run_dir}: {sum(b for _, b, _ in sizes) / 1e6:.2f} MB → {sum(x for _, _, x in sizes) / 1e6:.2f} MB")
    elif a.command == "save":
      table = state.save(a.segment_dir, a.state_dir)
      print(f"saved {a.segment_dir} into {a.state_dir}: {table}" if table else f"{a.state_dir} holds {a.segment_dir} already: nothing saved")
    elif a.command == "restore":
      paths = state.restore(a.state_dir, a.run_dir)
      print(f"restored {len(paths)} logs into {a.run_dir}")
    else:
      paths = carry.merge(a.stub_dir, a.run_dir)
      print(f"merged {len(paths)} logs into {a.run_dir}" + ("" if paths else " (nothing new: merged before)"))
  except ValueError as e:
    print(f"warpevo-carry: error: {e}", file=sys.stderr)
    return 2
  return 0


if __name__ == "__main__":
  raise SystemExit(main())
