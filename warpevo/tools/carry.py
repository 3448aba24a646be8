"""``warpevo-carry``: take a run elsewhere (a cluster's scratch, a machine that keeps nothing) and its training back.

``warpevo-carry stub RUN_DIR STUB_DIR`` writes a small run dir (each replication's config and last
checkpoint) that ``warpevo-train resume=STUB_DIR`` continues exactly as it would RUN_DIR.
``warpevo-carry merge STUB_DIR RUN_DIR`` joins what the stub trained there back onto RUN_DIR's full logs
(and its summary.json), as if RUN_DIR itself had been resumed. Merging the same stub twice changes nothing.
``warpevo-carry compact RUN_DIR`` rewrites its logs, same messages, in full-size chunks (training closes one
per generation): a third of the bytes for the generations, e.g. before a stub dir travels back.

  warpevo-carry stub runs/h11 /scratch/h11          # there: warpevo-train resume=/scratch/h11 wall_limit=…
  warpevo-carry compact /scratch/h11                 # there, before it comes back
  warpevo-carry merge /scratch/h11 runs/h11
"""

from __future__ import annotations

import argparse
import os
import sys

from warpevo import carry

COMMANDS = {
  "stub": ("write RUN_DIR's stub into the new or empty STUB_DIR", ("run_dir", "stub_dir")),
  "merge": ("merge what STUB_DIR trained into RUN_DIR", ("stub_dir", "run_dir")),
  "compact": ("rewrite RUN_DIR's logs in full-size chunks", ("run_dir",)),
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
    else:
      paths = carry.merge(a.stub_dir, a.run_dir)
      print(f"merged {len(paths)} logs into {a.run_dir}" + ("" if paths else " (nothing new: merged before)"))
  except ValueError as e:
    print(f"warpevo-carry: error: {e}", file=sys.stderr)
    return 2
  return 0


if __name__ == "__main__":
  raise SystemExit(main())
