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
"""

from __future__ import annotations

import argparse
import os
import sys

from warpevo import carry


def main(argv: list[str] | None = None) -> int:
  p = argparse.ArgumentParser(prog="warpevo-carry", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
  sub = p.add_subparsers(dest="command", required=True)
  s = sub.add_parser("stub", help="write RUN_DIR's stub into the new or empty STUB_DIR")
  s.add_argument("run_dir")
  s.add_argument("stub_dir")
  m = sub.add_parser("merge", help="merge what STUB_DIR trained into RUN_DIR")
  m.add_argument("stub_dir")
  m.add_argument("run_dir")
  c = sub.add_parser("compact", help="rewrite RUN_DIR's logs in full-size chunks")
  c.add_argument("run_dir")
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
