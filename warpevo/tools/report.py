"""``warpevo-report DIR…``: the study's table, statistics and figures from run directories.

Finds every ``seed_*.mcap`` under the given directories (a run dir, a multirun dir, or several), groups the
replications by condition (env, network, strategy, and any other setting that changes results and differs between
replications of the same env, network and strategy, e.g. ``physics.iterations=3``), and writes into ``--out`` (default ``DIR/report``):
``report.md`` (per condition n, mean, population sd, median of best post-evaluation fitness, the paper's
numbers where the condition matches, Mann–Whitney U, p and rank-biserial effect size between conditions
of the same env; the same for the training return per commanded behaviour over each replication's last
``--window`` generations: which behaviour a condition learns or misses), ``curves.png`` (best
post-evaluation fitness over steps, mean ± sd band per condition, up to the steps all its replications
reached) and ``boxplot.png``. ``--best``: each condition's best replication (highest best post-evaluation
fitness) re-simulated on the CPU by warpevo-replay into ``best_<env>_<network>_<strategy>/`` (filmstrips per
behaviour, modularity heat-map, replay.json) and tabled: its behaviour-differentiation matrix, unit
separation and the replayed against the logged fitness. ``--behaviours``: every replication's best policy replayed and classified by what it does
(``warpevo.tools.behaviours``: classes per condition and command, Fisher's p, ``behaviours.png``, the typical
replication's filmstrips). ``--below X [X…]``: per behaviour and threshold, how many replications'
returns stay below X (a local optimum such as the Hopper's fall, ~63) and Fisher's exact p between
conditions. ``--steps N``: every replication as it stood at N steps
(its generations after them left out, so its best post-evaluation fitness and returns are those logged by
then; one that has not got there is left out and named) — conditions of a study in progress compared at one
budget.
"""

from __future__ import annotations

import argparse
import os
import re
import sys
import warnings
from collections import defaultdict
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")  # --best and --behaviours render: read when mujoco is first imported

import numpy as np  # noqa: E402

from warpevo import dataset
from warpevo.envs import BEHAVIOURS
from warpevo.log.reader import RunRecord, read
from warpevo.resume import RESUMABLE, flat
from warpevo.stats import PAPER, Summary, compare, fisher

# Settings that name a condition in its first three fields, or cannot change results (resume's RESUMABLE).
NOT_VARIANTS = RESUMABLE | {"seed", "replications", "env.name", "network.type", "network.split", "strategy.name"}


def condition(rec: RunRecord) -> tuple[str, str, str, str]:
  """(env, network, strategy, variant): the variant is empty until group sets it."""
  c = rec.config
  net = c["network"]["type"] + (f"-{c['network']['split']}" if c["network"]["type"] == "gated" and c["network"]["split"] != "paper" else "")
  return (c["env"]["name"], net, c["strategy"]["name"], "")


def label(key: tuple) -> str:
  """A condition in text: ``hopper / standard / paired`` (`` / physics.iterations=3`` with a variant)."""
  return " / ".join(k for k in key if k)


def cells(key: tuple) -> str:
  """A condition's env, network and strategy table cells, its variant beside the strategy."""
  return f"{key[0]} | {key[1]} | {key[2]}" + (f" ({key[3]})" if key[3] else "")


def collect(dirs: list[str]) -> tuple[dict[tuple, list[RunRecord]], dict[str, tuple]]:
  """The replications under ``dirs`` — run logs (``seed_*.mcap``) and datasets (``*.npz`` files that are
  warpevo.dataset's; a file named directly must be one) — with a post-evaluation, by condition (``group``); and what the datasets store of what
  their replications' policies do (``behaviours.Behaviours.row`` by record path)."""
  recs, stored = [], {}
  for d in dirs:
    found = sorted([*Path(d).rglob("seed_*.mcap"), *(p for p in Path(d).rglob("*.npz") if dataset.is_dataset(str(p)))])
    for p in [Path(d)] if Path(d).is_file() else found:
      if p.suffix == ".npz":
        some, behaviours = dataset.read(str(p))
        stored.update({r.path: behaviours.row(i) for i, r in enumerate(some)} if behaviours else {})
        recs += some
        continue
      rec = read(str(p))
      if rec.run is not None and rec.best_post_fitness is not None:
        recs.append(rec)
  return group(recs), stored


def group(recs: list[RunRecord]) -> dict[tuple, list[RunRecord]]:
  """The replications by condition. Those of one env, network and strategy that differ in another setting
  that changes results (say ``physics.iterations``) are split by it: the variant names each one's values."""
  groups: dict[tuple, list[RunRecord]] = defaultdict(list)
  for rec in recs:
    groups[condition(rec)].append(rec)
  split: dict[tuple, list[RunRecord]] = defaultdict(list)
  for key, same in groups.items():
    flats = [flat(r.config) for r in same]
    varying = sorted(k for k in set().union(*flats) - NOT_VARIANTS if len({repr(f.get(k)) for f in flats}) > 1)
    for rec, f in zip(same, flats):
      split[key[:3] + (", ".join(f"{k}={f.get(k)}" for k in varying),)].append(rec)
  return dict(sorted(split.items()))


def curve(rec: RunRecord, grid: np.ndarray) -> np.ndarray:
  steps = np.array([g["steps"] for g in rec.generations], float)
  best = np.array([np.nan if g["best_post_fitness"] is None else g["best_post_fitness"] for g in rec.generations], float)
  idx = np.searchsorted(steps, grid, side="right") - 1
  out = np.where(idx >= 0, best[np.clip(idx, 0, None)], np.nan)
  out[grid > steps[-1]] = np.nan
  return out


def band(recs: list[RunRecord], points: int = 200) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
  """(steps, mean, sd) of the replications' best post-evaluation curves, up to the steps every one of them
  reached: beyond, a mean over the replications still running would be another sample (cut runs)."""
  grid = np.linspace(0, min(r.generations[-1]["steps"] for r in recs), points)
  ys = np.array([curve(r, grid) for r in recs])
  with warnings.catch_warnings():  # before its first post-evaluation a replication's curve is NaN
    warnings.simplefilter("ignore", RuntimeWarning)
    return grid, np.nanmean(ys, 0), np.nanstd(ys, 0)


def figures(groups: dict, out: Path) -> list[str]:
  import matplotlib

  matplotlib.use("Agg")
  import matplotlib.pyplot as plt

  names = []
  fig, axes = plt.subplots(1, len({k[0] for k in groups}), figsize=(6 * len({k[0] for k in groups}), 4), squeeze=False)
  envs = sorted({k[0] for k in groups})
  for ax, env in zip(axes[0], envs):
    for key, recs in groups.items():
      if key[0] != env:
        continue
      grid, mean, sd = band(recs)
      (line,) = ax.plot(grid / 1e6, mean, label=f"{label(key[1:])} (n={len(recs)})")
      ax.fill_between(grid / 1e6, mean - sd, mean + sd, color=line.get_color(), alpha=0.2)
    ax.set_title(env)
    ax.set_xlabel("steps (millions)")
    ax.set_ylabel("best post-evaluation fitness")
    ax.legend(fontsize=8)
  fig.tight_layout()
  fig.savefig(out / "curves.png", dpi=120)
  plt.close(fig)
  names.append("curves.png")
  fig, ax = plt.subplots(figsize=(max(4, 1.6 * len(groups)), 4))
  ax.boxplot([np.array([r.best_post_fitness for r in recs], dtype=float) for recs in groups.values()])
  ax.set_xticks(range(1, len(groups) + 1), [label(k).replace(" / ", "\n") for k in groups], fontsize=8)
  ax.set_ylabel("best post-evaluation fitness")
  fig.tight_layout()
  fig.savefig(out / "boxplot.png", dpi=120)
  plt.close(fig)
  names.append("boxplot.png")
  return names


def behaviour_tables(groups: dict, pairs: list[tuple], window: int, below: tuple[float, ...] = ()) -> list[str]:
  """Which behaviours each condition learned: the training episodes' mean return per commanded behaviour
  over each replication's last `window` generations (inspect's ``return bN``), and U tests between
  conditions per behaviour (a replication with no episode of a behaviour in the window is left out). Per
  threshold in ``below``: per behaviour, how many replications stay under that return (a local optimum, e.g.
  the Hopper's fall at ~63) and Fisher's exact p between conditions."""
  by = {key: np.array([r.returns_by_behaviour(window) for r in recs], float) for key, recs in groups.items()}
  cuts = "".join(f", below {x:g}" for x in below)
  heads = " | ".join(f"behaviour {b + 1}: median (min–max){cuts}" for b in range(BEHAVIOURS))
  lines = ["", f"Training return by commanded behaviour: each replication's mean over its last {window} generations.", ""]
  lines += [f"| env | network | strategy | n | {heads} |", "|---|---|---|---|" + "---|" * BEHAVIOURS]
  ran = {key: [col[np.isfinite(col)] for col in r.T] for key, r in by.items()}  # per behaviour, the replications that ran it
  for key, cols in ran.items():
    row = []
    for col in cols:
      s = Summary.of(col) if col.size else None
      cell = "—" if s is None else f"{s.median:.1f} ({s.minimum:.1f}–{s.maximum:.1f})"
      row.append(cell + "".join(f", {int((col < x).sum())} of {col.size}" for x in below))
    lines.append(f"| {cells(key)} | {len(by[key])} | {' | '.join(row)} |")
  if pairs:
    extra = "".join(f" below {x:g}: Fisher p |" for x in below)
    lines += ["", f"| first | second | behaviour | U | p | effect r |{extra}", "|---|---|---|---|---|---|" + "---|" * len(below)]
    for a, b in pairs:
      for k, (x, y) in enumerate(zip(ran[a], ran[b])):
        c = compare(x, y) if x.size and y.size else None
        stats = "— | — | —" if c is None else f"{c.u:.1f} | {c.p:.4g} | {c.effect:+.3f}"
        for t in below:
          stats += " | —" if c is None else f" | {fisher(int((x < t).sum()), x.size, int((y < t).sum()), y.size):.4g}"
        lines.append(f"| {label(a)} | {label(b)} | {k + 1} | {stats} |")
  return lines


def best_policies(groups: dict, out: Path, episodes: int = 8) -> list[str]:
  """Each condition's best replication replayed (see the module docstring); the report's lines for them."""
  from warpevo.tools import replay

  lines = [
    "",
    f"Best policy per condition, re-simulated on the CPU (warpevo-replay, {episodes} episodes per behaviour): reward of each behaviour when commanded 1 or 2.",
    "",
  ]
  lines += [
    "| env | network | strategy | log | best post-evaluation: logged | replayed | commanded 1: reward 1, 2 | commanded 2: reward 1, 2 | differentiation | unit separation | figures |",
    "|---|---|---|---|---|---|---|---|---|---|---|",
  ]
  for key, recs in groups.items():
    best = max(recs, key=lambda r: r.best_post_fitness)
    name = "best_" + re.sub(r"[^A-Za-z0-9._-]+", "-", "_".join(k for k in key if k))
    res = replay.replay(best, str(out / name), "cpu", episodes, True)
    m = res["behaviour_matrix"]
    sep = f"{res['separation_activation']:.3f}" + ("" if res["separation_gate"] is None else f" (gates {res['separation_gate']:.3f})")
    figs = ", ".join(f"[{f.removesuffix('.png')}]({name}/{f})" for f in ("behaviour_1.png", "behaviour_2.png", "modularity.png"))
    lines.append(
      f"| {cells(key)} | {best.path} | {res['logged_best_post_fitness']:.2f} | {res['post_evaluation_fitness']:.2f} | "
      f"{m[0][0]:.1f}, {m[0][1]:.1f} | {m[1][0]:.1f}, {m[1][1]:.1f} | {res['differentiation']:.1f} | {sep} | {figs} |"
    )
  return lines


def incomplete(groups: dict) -> str:
  """The unfinished replications, counted per run dir ("DIR: 3 of 20 (seed_1, seed_4, seed_9)"; "all" when none finished)."""
  dirs: dict[str, list[RunRecord]] = defaultdict(list)
  for recs in groups.values():
    for r in recs:
      dirs[os.path.dirname(r.path)].append(r)
  parts = []
  for d, recs in dirs.items():
    cut = [Path(r.path).stem for r in recs if not r.complete]
    if cut:
      parts.append(f"{d}: {'all' if len(cut) == len(recs) else len(cut)} of {len(recs)}" + ("" if len(cut) == len(recs) else f" ({', '.join(cut)})"))
  return "; ".join(parts)


def metres_per_speed(rec: RunRecord) -> float | None:
  """The control dt of an Ant run with the paper's rewards, else None. The study's Ant numbers are its code's
  reward, a speed (step / dt) per control step; the paper's formula, warpevo's default, is the step itself
  (metres), so the study's fitness × dt is the same walk in warpevo's units (less the code's 0.01 a step of
  bonus and its small costs)."""
  c = rec.config
  if c["env"]["name"] != "ant" or c["env"].get("reward_variant", "paper") != "paper":
    return None
  return c["physics"]["timestep"] * c["physics"]["substeps"]


def markdown(
  groups: dict,
  figs: list[str],
  window: int,
  best: list[str] | None = None,
  steps: int | None = None,
  short: list[str] | None = None,
  below: tuple[float, ...] = (),
) -> str:
  lines = ["# warpevo report", "", "Best post-evaluation fitness per replication, grouped by condition. Population sd (ddof 0), as the study reported.", ""]
  lines += ["| env | network | strategy | n | mean | sd | median | min | max | paper (n, mean, sd) |", "|---|---|---|---|---|---|---|---|---|---|"]
  scaled = False
  for key, recs in groups.items():
    s = Summary.of([r.best_post_fitness for r in recs])
    paper = None if key[3] else PAPER.get(key[:3])
    ptxt = "—" if paper is None else f"{paper[0]}, {paper[1]:.2f}, " + ("—" if paper[2] is None else f"{paper[2]:.2f}")
    if paper is not None and (dt := metres_per_speed(recs[0])) is not None:
      ptxt += f" (× dt: {paper[1] * dt:.2f})"
      scaled = True
    lines.append(f"| {cells(key)} | {s.n} | {s.mean:.2f} | {s.sd:.2f} | {s.median:.2f} | {s.minimum:.2f} | {s.maximum:.2f} | {ptxt} |")
  keys = list(groups)
  pairs = [(a, b) for i, a in enumerate(keys) for b in keys[i + 1 :] if a[0] == b[0]]
  if pairs:
    lines += ["", "Mann–Whitney U (two-sided) between conditions of one env; effect: rank-biserial r = 2U/(n1·n2) − 1 (> 0: the first is larger).", ""]
    lines += ["| first | second | U | p | effect r |", "|---|---|---|---|---|"]
    for a, b in pairs:
      c = compare([r.best_post_fitness for r in groups[a]], [r.best_post_fitness for r in groups[b]])
      lines.append(f"| {label(a)} | {label(b)} | {c.u:.1f} | {c.p:.4g} | {c.effect:+.3f} |")
  lines += behaviour_tables(groups, pairs, window, below)
  lines += best or []
  if steps is not None:
    lines += ["", RunRecord.at_steps_note(steps)]
    if short:
      lines += [f"Not there yet, left out: {', '.join(short)}"]
  elif unfinished := incomplete(groups):
    lines += ["", f"Incomplete runs (last recorded best post-evaluation used): {unfinished}"]
  caveat = "warpevo's progress rewards use the torso's (x, y): ~10% (Hopper) / ~5% (Ant) larger than the study's for the same motion, and the physics differ (MuJoCo vs pybullet): compare rankings and effect sizes with the paper, not raw fitness."
  if scaled:
    caveat += " «× dt»: the study's Ant fitness was its code's reward, a speed per step (plus 0.01 a step, less small costs); times the control dt it is the metres walked, warpevo's paper-formula Ant fitness."
  lines += ["", caveat, ""]
  lines += [f"![{f}]({f})" for f in figs]
  return "\n".join(lines) + "\n"


def _parser() -> argparse.ArgumentParser:
  p = argparse.ArgumentParser(prog="warpevo-report", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
  p.add_argument("dirs", nargs="+", help="run dirs, multirun dirs or MCAP files")
  p.add_argument("--out", help="output directory (default: DIR/report of the first DIR)")
  p.add_argument("--window", type=int, default=150, help="generations over which the returns by behaviour are taken (default 150, as warpevo-inspect)")
  p.add_argument("--best", action="store_true", help="also replay each condition's best policy (CPU; ~1 min per 500-step Hopper policy)")
  p.add_argument("--steps", type=int, help="compare the replications as they stood at this many steps (runs in progress)")
  p.add_argument("--behaviours", action="store_true", help="also replay every replication's best policy and classify what it does (warpevo.tools.behaviours)")
  p.add_argument("--episodes", type=int, default=8, help="episodes per command for --behaviours (default 8)")
  p.add_argument("--device", default="cpu", help="where --behaviours replays: cpu (default) or cuda:N")
  p.add_argument(
    "--below",
    type=float,
    nargs="+",
    default=[],
    metavar="X",
    help="count the replications whose return per behaviour stays below each X (e.g. 70: the Hopper's quick fall; 300: any fall), Fisher's exact p",
  )
  return p


def _bad_arguments(a: argparse.Namespace) -> str | None:
  """What is wrong with the parsed arguments a, or None."""
  if a.window < 1:
    return f"--window={a.window} must be >= 1"
  if a.steps is not None and a.steps < 1:
    return f"--steps={a.steps} must be >= 1"
  if a.episodes < 1:
    return f"--episodes={a.episodes} must be >= 1"
  if a.steps is not None and (a.best or a.behaviours):
    return "--best and --behaviours replay the latest best policies, --steps compares at an earlier point: use one of them"
  missing = [d for d in a.dirs if not os.path.exists(d)]
  if missing:
    return f"no such file or directory: {missing[0]!r}"
  return None


def main(argv: list[str] | None = None) -> int:
  a = _parser().parse_args(argv)
  bad = _bad_arguments(a)
  if bad is not None:
    print(f"warpevo-report: error: {bad}", file=sys.stderr)
    return 2
  try:
    (groups, stored), short = collect(a.dirs), []
  except ValueError as e:
    print(f"warpevo-report: error: {e}", file=sys.stderr)
    return 2
  if a.steps is not None:
    cut = {key: [(r, r.at_steps(a.steps)) for r in recs] for key, recs in groups.items()}
    short = [r.path for pairs in cut.values() for r, c in pairs if c is None]
    kept = {key: [c for _, c in pairs if c is not None and c.best_post_fitness is not None] for key, pairs in cut.items()}
    groups = {key: recs for key, recs in kept.items() if recs}
  if not groups:
    print(
      f"warpevo-report: error: no warpevo run logs (seed_*.mcap) or datasets (*.npz) with a post-evaluation under {', '.join(map(repr, a.dirs))}",
      file=sys.stderr,
    )
    return 2
  out = Path(a.out or (Path(a.dirs[0]) if Path(a.dirs[0]).is_dir() else Path(a.dirs[0]).parent) / "report")
  out.mkdir(parents=True, exist_ok=True)
  figs = figures(groups, out)
  extra = best_policies(groups, out) if a.best else []
  if a.behaviours:
    from warpevo.tools import behaviours

    results = {key: behaviours.of_condition(recs, stored, a.episodes, a.device) for key, recs in groups.items()}
    keys = list(groups)
    pairs = [(x, y) for i, x in enumerate(keys) for y in keys[i + 1 :] if x[0] == y[0]]
    extra += behaviours.tables(results, label, pairs) + behaviours.typical(groups, label, out, a.episodes)
    figs.append(behaviours.scatter(results, label, out))
  text = markdown(groups, figs, a.window, extra or None, a.steps, short, tuple(a.below))
  (out / "report.md").write_text(text)
  print(text)
  print(f"written: {out / 'report.md'}")
  return 0


if __name__ == "__main__":
  sys.exit(main())
