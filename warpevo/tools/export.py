"""``warpevo-export RUN.mcap OUT.npz``: a replication's best post-evaluated policy as a file of plain arrays
— θ, the observation normaliser, the network's shape and the robot's name — to run the controller outside
warpevo: ``warpevo.Policy.load(OUT)``, or ``np.load(OUT, allow_pickle=False)`` and the layout in
warpevo/network.py.

``warpevo-export --dataset RUN_DIR OUT.npz``: a finished run dir's replications (one condition) as a dataset
(``warpevo.dataset``: configs, best policies, results and curves, no logs) that ``warpevo-report`` reads as
it reads run dirs; ``--episodes N`` also replays every best policy N episodes per command on the CPU and
stores what it does (``warpevo-report --behaviours --episodes N`` then reads it instead of replaying)."""

from __future__ import annotations

import argparse
import os
import sys

from warpevo import dataset
from warpevo.policy import Policy


def _policy(run: str, out: str) -> str:
  try:
    policy = Policy.load(run)
  except OSError as e:
    raise ValueError(f"cannot read {run!r}: {e.strerror}") from None
  try:
    policy.save(out)
  except OSError as e:
    raise ValueError(f"cannot write {out!r}: {e.strerror}") from None
  net = policy.net
  return (
    f"{out}: {policy.env} policy, {policy.obs_size} observations + behaviour inputs → {net.nhidden} hidden ({net.ngated} gated) → {net.nout} actions;"
    f" post-evaluation fitness {policy.fitness:.2f}"
  )


def _dataset(run_dir: str, out: str, episodes: int, every: int, tail: int) -> str:
  from warpevo.tools import behaviours, report

  if not os.path.isdir(run_dir):
    raise ValueError(f"--dataset takes a run dir; {run_dir!r} is not a directory")
  groups, _ = report.collect([run_dir])
  if len(groups) != 1:
    found = ", ".join(map(report.label, groups)) or "none with a post-evaluation"
    raise ValueError(f"{run_dir!r} holds {len(groups)} conditions ({found}); a dataset holds one: export each run dir")
  (key, recs), *_ = groups.items()
  unfinished = [r.path for r in recs if not r.complete]
  if unfinished:
    raise ValueError(f"{unfinished[0]} is not finished (no summary): a dataset holds results")
  replayed = behaviours.replay_condition(recs, episodes, "cpu") if episodes else None
  dataset.write(out, recs, replayed, every, tail)
  return f"{out}: {report.label(key)}, {len(recs)} replications{f', {episodes} episodes per command replayed' if episodes else ''}, {os.path.getsize(out) / 1e3:.0f} kB"


def main(argv: list[str] | None = None) -> int:
  p = argparse.ArgumentParser(prog="warpevo-export", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
  p.add_argument("run", help="a seed_<seed>.mcap file (with --dataset: a run dir)")
  p.add_argument("out", help="the .npz file to write")
  p.add_argument("--dataset", action="store_true", help="write the run dir's replications as a dataset (warpevo.dataset)")
  p.add_argument("--episodes", type=int, default=0, help="with --dataset: replay each best policy this many episodes per command and store what it does")
  p.add_argument("--every", type=int, default=dataset.EVERY, help=f"with --dataset: keep every k-th generation of the curves (default {dataset.EVERY})")
  p.add_argument("--tail", type=int, default=dataset.TAIL, help=f"with --dataset: keep the last T generations whole (default {dataset.TAIL})")
  a = p.parse_args(argv)

  def error(line: str) -> int:
    print(f"warpevo-export: error: {line}", file=sys.stderr)
    return 2

  if not a.out.endswith(".npz"):
    return error(f"output {a.out!r} must end in .npz")
  for name in ("episodes", "every", "tail"):
    low = 0 if name == "episodes" else 1
    if getattr(a, name) < low:
      return error(f"--{name}={getattr(a, name)} must be >= {low}")
  try:
    line = _dataset(a.run, a.out, a.episodes, a.every, a.tail) if a.dataset else _policy(a.run, a.out)
  except OSError as e:  # the dataset's files
    return error(f"cannot read or write {e.filename!r}: {e.strerror}")
  except ValueError as e:
    return error(str(e))
  print(line)
  return 0


if __name__ == "__main__":
  raise SystemExit(main())
