"""Do trained policies behave the same under other package versions? Every run's best policies replayed from
the same initial states, then compared pairwise.

``replay`` evaluates each run's best post-evaluation policy per replication (``warpevo.policies``) for
``--episodes`` episodes per behaviour, on initial conditions and action noise drawn from ``--seed``, and writes every episode's return, length, end reason and line-search-limit flag, with the
versions and the device, to a JSON file. Run it once per set of versions (each in its own environment).
``compare`` pairs two such files episode by episode and prints, per run and behaviour, the mean return and
episode length under each, the episodes that fell, and the Wilcoxon signed-rank p over the policies' mean
returns (one pair per policy: the unit that was trained) and over single episodes. A chaotic system makes
single episodes diverge, so the question is whether the returns shift on the whole, not whether each
episode repeats.

  python tools/equivalence.py replay RUN_DIR... --episodes 10 --out new.json --device cuda:0
  python tools/equivalence.py compare old.json new.json
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
import time
from pathlib import Path

import mujoco
import mujoco_warp
import numpy as np
import warp as wp
from scipy import stats

from warpevo.device import resolve
from warpevo.policies import best_policies, evaluate
from warpevo.rollout import REASONS


def run_name(path: str) -> str:
  """A run's name in the files: the directory's own name (its parent's for a ``stub`` directory) or the
  dataset file's stem, so that study/*.npz pair with the study's run dirs of the same names."""
  p = Path(path)
  return p.parent.name if p.name == "stub" else p.stem if p.suffix == ".npz" else p.name


def replay(runs: list[str], episodes: int, seed: int, device: str) -> dict:
  """Every run's best policies, `episodes` episodes per behaviour each, as one batch per run."""
  out: dict = {
    "versions": {"warp": wp.__version__, "mujoco_warp": mujoco_warp.__version__, "mujoco": mujoco.__version__, "python": platform.python_version()},
    "device": wp.get_device(device).name,
    "episodes": episodes,
    "seed": seed,
    "runs": {},
  }
  for path in runs:
    cfg, _, best = best_policies(path)
    t0 = time.perf_counter()
    batch, res = evaluate(cfg, best, episodes, device, seed)
    out["runs"][run_name(path)] = {
      "env": cfg.env.name,
      "policies": batch.npolicy,
      "seconds": time.perf_counter() - t0,
      "policy": batch.policy.tolist(),
      "behaviour": batch.behaviour.tolist(),
      "returns": res.returns.tolist(),
      "lengths": res.lengths.tolist(),
      "reasons": res.reasons.tolist(),
      "ls_limit": res.ls_limit.astype(int).tolist(),
    }
    print(
      f"{run_name(path)}: {batch.npolicy} policies, {len(batch.policy)} episodes, {res.lengths.sum()} steps in {time.perf_counter() - t0:.1f} s", flush=True
    )
  return out


def _wilcoxon(a: np.ndarray, b: np.ndarray) -> float:
  return float(stats.wilcoxon(a, b).pvalue) if np.any(a != b) else 1.0


def compare(a: dict, b: dict) -> str:
  """A markdown table: per run (in both files) and behaviour, a against b."""
  if (a["episodes"], a["seed"]) != (b["episodes"], b["seed"]):
    raise ValueError(f"the files replayed different episodes: episodes/seed {a['episodes']}/{a['seed']} against {b['episodes']}/{b['seed']}")
  va, vb = (f"MJWarp {x['versions']['mujoco_warp']} + Warp {x['versions']['warp']}" for x in (a, b))
  lines = [
    f"A: {va} on {a['device']}; B: {vb} on {b['device']}; {a['episodes']} episodes per behaviour and policy, the same initial states.",
    "",
    "| run | behaviour | policies | return A | return B | p (policy means) | p (episodes) | length A | length B | fell A | fell B | line-search limit A | B |",
    "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
  ]
  fell = REASONS.index("fell")
  for name in (n for n in a["runs"] if n in b["runs"]):
    ra, rb = a["runs"][name], b["runs"][name]
    if ra["policy"] != rb["policy"] or ra["behaviour"] != rb["behaviour"]:
      raise ValueError(f"{name}: the two files hold different policies or behaviours")
    policy, behaviour = np.array(ra["policy"]), np.array(ra["behaviour"])
    x = {k: (np.array(ra[k], float), np.array(rb[k], float)) for k in ("returns", "lengths", "reasons", "ls_limit")}
    for beh in (0, 1):
      m = behaviour == beh
      means = [np.array([ret[m & (policy == p)].mean() for p in range(ra["policies"])]) for ret in x["returns"]]
      cells = [
        f"{x['returns'][0][m].mean():.1f}",
        f"{x['returns'][1][m].mean():.1f}",
        f"{_wilcoxon(*means):.2g}",
        f"{_wilcoxon(x['returns'][0][m], x['returns'][1][m]):.2g}",
        f"{x['lengths'][0][m].mean():.1f}",
        f"{x['lengths'][1][m].mean():.1f}",
        f"{int(np.sum(x['reasons'][0][m] == fell))}",
        f"{int(np.sum(x['reasons'][1][m] == fell))}",
        f"{x['ls_limit'][0][m].mean():.0%}",
        f"{x['ls_limit'][1][m].mean():.0%}",
      ]
      lines.append(f"| {name} | {beh + 1} | {ra['policies']} | " + " | ".join(cells) + " |")
  return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
  p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
  sub = p.add_subparsers(dest="command", required=True)
  rp = sub.add_parser("replay", help="replay every run's best policies and write a JSON file")
  rp.add_argument("runs", nargs="+", help="run dirs, stub dirs or dataset files (study/*.npz) with post-evaluated policies")
  rp.add_argument("--episodes", type=int, default=10, help="episodes per behaviour and policy")
  rp.add_argument("--seed", type=int, default=0, help="seed of the initial conditions and action noise")
  rp.add_argument("--device", default="auto")
  rp.add_argument("--out", required=True, help="the JSON file to write")
  cp = sub.add_parser("compare", help="compare two replay files")
  cp.add_argument("a")
  cp.add_argument("b")
  args = p.parse_args(argv)
  if args.command == "compare":
    try:
      print(compare(*(json.loads(Path(f).read_text()) for f in (args.a, args.b))))
    except (OSError, ValueError, KeyError) as e:
      p.error(str(e))
    return 0
  if args.episodes < 1:
    p.error(f"--episodes {args.episodes}: must be ≥ 1")
  Path(args.out).write_text(json.dumps(replay(args.runs, args.episodes, args.seed, resolve(args.device))))
  return 0


if __name__ == "__main__":
  sys.exit(main())
