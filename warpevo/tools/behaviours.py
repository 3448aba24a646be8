"""``warpevo-report --behaviours``: what each condition's trained policies do, not only how much they earn.

Every replication's best post-evaluation policy is replayed for ``episodes`` episodes per commanded
behaviour (one batch per condition, initial conditions from a fixed seed: ``warpevo.policies``), each
episode described and classified (``warpevo.descriptors``). A replication *performs* a commanded behaviour
*as named* when more than half of its episodes under that command fall in the class the command names
(its robot's ``env.robot.classes``: the Hopper's forward, in place; the Ant's commanded heading). The report gains, per condition and
command, how many replications' policies fall mostly in each class, how many perform both commands as named
(one controller, two behaviours: the study's question), Fisher's exact p between the conditions of one robot
on each of these counts, a scatter of each policy's mean displacement against its
mean height per command (``behaviours.png``), and the filmstrips of each condition's typical replication
(median best post-evaluation fitness) beside the best one's (``--best``).
"""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import numpy as np

from warpevo import descriptors, envs
from warpevo.config import from_dict
from warpevo.log.reader import RunRecord
from warpevo.policies import best_policy, evaluate
from warpevo.stats import fisher


@dataclasses.dataclass
class Behaviours:
  """One condition's policies replayed: per replication (the condition's order) and command (0, 1)."""

  env: str
  classes: envs.Classes  # how its robot's episodes are named
  majority: list[list[str]]  # [replication][command]: the class of most of its episodes ("mixed" if none has > half)
  counts: list[list[dict[str, int]]]  # [replication][command]: episodes per class
  means: list[list[dict[str, float]]]  # [replication][command]: descriptor means
  episodes: int

  def row(self, i: int) -> tuple:
    """Replication i's part: (majority, counts, means, episodes), as ``joined`` takes them."""
    return self.majority[i], self.counts[i], self.means[i], self.episodes

  @staticmethod
  def joined(env: str, classes: envs.Classes, rows: list[tuple]) -> Behaviours:
    """The replications' ``row``s as one condition's."""
    return Behaviours(env, classes, [r[0] for r in rows], [r[1] for r in rows], [r[2] for r in rows], rows[0][3])

  def performing(self, command: int) -> int:
    """Replications whose policy performs `command` as named."""
    return sum(m[command] == self.classes.commanded[command] for m in self.majority)

  def performing_both(self) -> int:
    """Replications whose one policy performs each command as named: the study's question, answered yes."""
    return sum(tuple(m) == self.classes.commanded for m in self.majority)


def of_condition(recs: list[RunRecord], stored: dict[str, tuple], episodes: int, device: str) -> Behaviours:
  """What a condition's policies do: as a dataset stored it, where it holds every replication's replay at
  `episodes` episodes per command (replayed with replay_condition's seed, the same episodes), else
  replayed."""
  rows = [row for r in recs if (row := stored.get(r.path)) is not None and row[3] == episodes]
  if len(rows) == len(recs):
    env = from_dict(recs[0].config).env
    return Behaviours.joined(env.name, envs.spec(env).classes, rows)
  return replay_condition(recs, episodes, device)


def replay_condition(recs: list[RunRecord], episodes: int, device: str, seed: int = 0) -> Behaviours:
  """Every replication's best policy, `episodes` episodes per command, in one batch."""
  cfg = from_dict(recs[0].config)
  best = []
  for rec in recs:
    policy = best_policy(rec)
    if policy is None:
      raise ValueError(f"{rec.path}: no post-evaluated policy")
    best.append(policy[:3])
  batch, res = evaluate(cfg, best, episodes, device, seed)
  d = descriptors.describe(res.descriptors, res.lengths, res.reasons)
  spec = envs.spec(cfg.env)
  classes = descriptors.classify(spec.classes, batch.behaviour, d)
  out = Behaviours(cfg.env.name, spec.classes, [], [], [], episodes)
  for p in range(len(recs)):
    majority, counts, means = [], [], []
    for b in range(envs.BEHAVIOURS):
      m = (batch.policy == p) & (batch.behaviour == b)
      c = {name: int(np.sum(classes[m] == name)) for name in spec.classes.names}
      top = max(c, key=lambda k: c[k])
      majority.append(top if 2 * c[top] > m.sum() else "mixed")
      counts.append(c)
      means.append({name: float(d[name][m].mean()) for name in descriptors.MEASURES})
    out.majority.append(majority)
    out.counts.append(counts)
    out.means.append(means)
  return out


def tables(results: dict[tuple, Behaviours], label, pairs: list[tuple]) -> list[str]:
  """The report's lines: classes per condition and command, the replications doing both, then Fisher's p
  between conditions."""
  lines = [
    "",
    "What the best policies do: each replication's best policy replayed, its class the one of most of its episodes per command (docs/behaviours.md).",
    "",
  ]
  lines += [
    "| condition | command | named | replications performing it as named | by class (replications) | mean displacement dx, dy (m) | mean height (m) | hops |"
  ]
  lines += ["|---|---|---|---|---|---|---|---|"]
  for key, r in results.items():
    for b in range(envs.BEHAVIOURS):
      named = r.classes.commanded[b]
      by = {c: sum(m[b] == c for m in r.majority) for c in (*r.classes.names, "mixed")}
      dx, dy = (np.mean([m[b][k] for m in r.means]) for k in ("dx", "dy"))
      height, hops = (np.mean([m[b][k] for m in r.means]) for k in ("height_mean", "hops"))
      lines.append(
        f"| {label(key)} | {b + 1} | {named} | {r.performing(b)} of {len(r.majority)} | {', '.join(f'{c} {n}' for c, n in by.items() if n)} | "
        f"{dx:+.2f}, {dy:+.2f} | {height:+.3f} | {hops:.1f} |"
      )
  lines += ["", "| condition | replications performing both commands as named |", "|---|---|"]
  lines += [f"| {label(key)} | {r.performing_both()} of {len(r.majority)} |" for key, r in results.items()]
  if pairs:
    lines += ["", "Fisher's exact p (two-sided) on the replications performing each command, and both, as named:", ""]
    lines += ["| first | second | command 1 | command 2 | both |", "|---|---|---|---|---|"]
    for a, b in pairs:
      ra, rb = results[a], results[b]
      counts = [(ra.performing(c), rb.performing(c)) for c in range(envs.BEHAVIOURS)] + [(ra.performing_both(), rb.performing_both())]
      ps = [fisher(x, len(ra.majority), y, len(rb.majority)) for x, y in counts]
      lines.append(f"| {label(a)} | {label(b)} | {' | '.join(f'{p:.3g}' for p in ps)} |")
  return lines


def scatter(results: dict[tuple, Behaviours], label, out: Path) -> str:
  """behaviours.png: per robot and command, each policy's mean displacement (axis rule: dx; heading: distance)
  against its mean height above the start, one colour per condition."""
  import matplotlib

  matplotlib.use("Agg")
  import matplotlib.pyplot as plt

  robots = {r.env: r.classes for r in results.values()}
  fig, axes = plt.subplots(len(robots), 2, figsize=(10, 4 * len(robots)), squeeze=False)
  for row, (env, classes) in zip(axes, sorted(robots.items())):
    for b, ax in enumerate(row):
      x_name = "dx" if classes.rule == "axis" else "distance"
      for key, r in results.items():
        if r.env == env:
          ax.scatter([m[b][x_name] for m in r.means], [m[b]["height_mean"] for m in r.means], label=label(key), s=18, alpha=0.8)
      ax.axvline(descriptors.PLACE_RADIUS, color="grey", lw=0.8, ls=":")
      if classes.rule == "axis":
        ax.axvline(-descriptors.PLACE_RADIUS, color="grey", lw=0.8, ls=":")
      ax.set_title(f"{env}: command {b + 1} ({classes.commanded[b]})")
      ax.set_xlabel(f"mean {x_name} (m)")
      ax.set_ylabel("mean height above the start (m)")
      ax.legend(fontsize=7)
  fig.tight_layout()
  fig.savefig(out / "behaviours.png", dpi=110)
  plt.close(fig)
  return "behaviours.png"


def typical(groups: dict[tuple, list[RunRecord]], label, out: Path, episodes: int) -> list[str]:
  """Each condition's median-fitness replication replayed with filmstrips (warpevo-replay); the lines."""
  from warpevo.tools import replay

  lines = ["", "Typical replication per condition (median best post-evaluation fitness), replayed:", ""]
  lines += ["| condition | log | best post-evaluation | command 1 | command 2 | filmstrips |", "|---|---|---|---|---|---|"]
  for key, recs in groups.items():
    rec = sorted(recs, key=lambda r: float(r.best_post_fitness or 0.0))[len(recs) // 2]  # collect keeps only post-evaluated ones
    name = "typical_" + re.sub(r"[^A-Za-z0-9._-]+", "-", "_".join(k for k in key if k))
    res = replay.replay(rec, str(out / name), "cpu", episodes, True)
    did = [", ".join(f"{c} {k}" for c, k in s["classes"].items() if k) for s in res["behaviours"]]
    figs = ", ".join(f"[{f.removesuffix('.png')}]({name}/{f})" for f in ("behaviour_1.png", "behaviour_2.png"))
    lines.append(f"| {label(key)} | {rec.path} | {rec.best_post_fitness:.2f} | {did[0]} | {did[1]} | {figs} |")
  return lines
