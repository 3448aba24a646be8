"""``warpevo-export RUN.mcap OUT.npz``: a replication's best post-evaluated policy as a file of plain arrays
— θ, the observation normaliser, the network's shape and the robot's name — to run the controller outside
warpevo: ``warpevo.Policy.load(OUT)``, or ``np.load(OUT, allow_pickle=False)`` and the layout in
warpevo/network.py."""

from __future__ import annotations

import argparse
import sys

from warpevo.policy import Policy


def main(argv: list[str] | None = None) -> int:
  p = argparse.ArgumentParser(prog="warpevo-export", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
  p.add_argument("run", help="a seed_<seed>.mcap file")
  p.add_argument("out", help="the .npz file to write")
  a = p.parse_args(argv)

  def error(line: str) -> int:
    print(f"warpevo-export: error: {line}", file=sys.stderr)
    return 2

  if not a.out.endswith(".npz"):
    return error(f"output {a.out!r} must end in .npz")
  try:
    policy = Policy.load(a.run)
  except OSError as e:
    return error(f"cannot read {a.run!r}: {e.strerror}")
  except ValueError as e:
    return error(str(e))
  try:
    policy.save(a.out)
  except OSError as e:
    return error(f"cannot write {a.out!r}: {e.strerror}")
  net = policy.net
  print(
    f"{a.out}: {policy.env} policy, {policy.obs_size} observations + behaviour inputs → {net.nhidden} hidden ({net.ngated} gated) → {net.nout} actions; post-evaluation fitness {policy.fitness:.2f}"
  )
  return 0


if __name__ == "__main__":
  raise SystemExit(main())
