"""Saved ttf curves (``--curves``): plotted (``--plot``) and tabulated per setting and seed (``--table``)."""

from __future__ import annotations

import itertools
import json

from .ttf import TTF_DEFAULTS

LABELS = {"es": "{}", "strategy": "{}", "network": "{}", "rank_within": "ranks within {}"}
"""How a setting's name (setting_label) words the choices it names only where they differ from the defaults."""


def plot_curves(curves_json: str, png: str) -> list[str]:
  """Best post-evaluation fitness against wall time, one line per seed and one colour per setting (named as
  --table names it, with its seeds' count); returns the legend's labels. The levels are dashed."""
  import matplotlib

  matplotlib.use("Agg")
  import matplotlib.pyplot as plt

  with open(curves_json) as f:
    data = json.load(f)
  settings: dict[str, list[dict]] = {}
  for run in data["runs"].values():
    settings.setdefault(setting_label(run), []).append(run)
  fig, ax = plt.subplots(figsize=(7, 4.5))
  labels = []
  for i, (setting, runs) in enumerate(settings.items()):
    worlds = sorted({run["worlds"] for run in runs})
    labels.append(f"{setting} ({'/'.join(map(str, worlds))} worlds, {len(runs)} seed{'s' * (len(runs) > 1)})")
    for j, run in enumerate(runs):
      c = [p for p in run["curve"] if p[2] is not None]
      ax.plot([p[0] for p in c], [p[2] for p in c], color=f"C{i}", lw=1.2, label=labels[-1] if j == 0 else None)
  for level in data["levels"]:
    ax.axhline(level, color="grey", lw=0.8, ls="--")
    ax.text(1.0, level, f" {level:g}", transform=ax.get_yaxis_transform(), va="center", fontsize=7, color="grey")
  ax.set_xlabel("wall time after compile (s)")
  ax.set_ylabel("best post-evaluation fitness")
  ax.set_title(f"{data['env']} — {data['device']}", fontsize=9)
  ax.legend(fontsize=8, loc="upper left")
  fig.tight_layout()
  fig.savefig(png, dpi=120)
  plt.close(fig)
  return labels


def setting_label(run: dict) -> str:
  """A curve's setting: what it trained, less the seed and the batch it trained in."""
  run = {**TTF_DEFAULTS, **run}
  named = "".join(label.format(run[k]) + ", " for k, label in LABELS.items() if run[k] != TTF_DEFAULTS[k])
  decay = "" if run["lr_decay"] == TTF_DEFAULTS["lr_decay"] else f"·{run['lr_decay']:g}^(t−1)"
  return f"{named}{run['pairs']} pairs, lr {run['lr']:g}{decay}, σ {run['sigma']:g}"


def leaves_fall(curve: list, fall: float) -> int | None:
  """The first generation from which behaviour 2's mean training return stays above `fall` (the study's mark
  of the fall), None if its last generation is at or below it; raises if the curve holds no returns."""
  b2 = [p[3][1] for p in curve]
  for g in range(len(b2), 0, -1):
    if b2[g - 1] <= fall:
      return g + 1 if g < len(b2) else None
  return 1


def _fitness_cell(fitness: float | None) -> str:
  """A table cell for a best post-evaluation fitness: "–" where there is none (the curve had ended, or no
  post-evaluation had run yet)."""
  return "–" if fitness is None else f"{fitness:.0f}"


def ttf_table(curves_json: list[str], at: list[int], fall: float) -> str:
  """Saved ttf curves as a markdown table, one block of rows per setting (env, device, strategy, network,
  pairs, lr, σ) and one column per seed: the best post-evaluation fitness at each generation of `at` and at
  the end (with the generation it ended at; the compiling generation is generation 1), the generation
  behaviour 2 leaves the fall (see leaves_fall; "–" for curves saved without returns), and each row's mean
  (population sd, as the study's). Below it, Mann–Whitney U between every two settings with at least two
  seeds each, at each generation of `at` and at the end. BENCHMARKS.md's ttf tables are its output."""
  from warpevo.stats import Summary, compare

  runs: dict[str, dict[int, dict]] = {}
  for path in curves_json:
    try:
      with open(path) as f:
        data = json.load(f)
      saved = [(run.get("seed", TTF_DEFAULTS["seed"]), f"{data['env']}, {data['device']}: {setting_label(run)}", run) for run in data["runs"].values()]
    except OSError as e:
      raise ValueError(f"--table {path}: {e.strerror}") from e
    except (ValueError, KeyError, TypeError, AttributeError) as e:
      raise ValueError(f"--table {path}: not a ttf curves file (as --curves writes them): {e!r}") from e
    for seed, setting, run in saved:
      if seed in runs.setdefault(setting, {}):
        raise ValueError(f"--table {path}: {setting}, seed {seed} is in more than one curve; give each seed once")
      runs[setting][seed] = run
  seeds = sorted({s for by_seed in runs.values() for s in by_seed})
  lines = ["| setting | " + " | ".join(f"seed {s}" for s in seeds) + " | mean (sd) |", "|---" * (len(seeds) + 2) + "|"]
  values: dict[tuple[str, str], list[float]] = {}  # (setting, when) → the seeds' fitness then

  def row(label: str, cells: dict[int, str], v: list[float] | None = None) -> None:
    summary = Summary.of(v) if v else None
    mean = f"{summary.mean:.0f} ({summary.sd:.0f})" if summary else ""
    lines.append(f"| {label} | " + " | ".join(cells.get(s, "") for s in seeds) + f" | {mean} |")

  whens = [f"generation {g}" for g in at] + ["the end"]
  for setting, by_seed in runs.items():
    best = {s: [p[2] for p in r["curve"]] for s, r in by_seed.items()}  # None before the first post-evaluation
    for g, when in zip(at, whens, strict=False):
      then = {s: b[g - 1] for s, b in best.items() if len(b) >= g}
      values[setting, when] = [v for v in then.values() if v is not None]
      row(f"{setting}: best post-evaluation at {when}", {s: _fitness_cell(then.get(s)) for s in best}, values[setting, when])
    values[setting, "the end"] = [b[-1] for b in best.values() if b[-1] is not None]
    row(f"{setting}: at the end (generation)", {s: f"{_fitness_cell(b[-1])} ({len(b)})" for s, b in best.items()}, values[setting, "the end"])
    left = {s: leaves_fall(r["curve"], fall) if len(r["curve"][0]) > 3 else "–" for s, r in by_seed.items()}
    row(f"{setting}: behaviour 2 leaves the fall ({fall:g}) at generation", {s: "never" if g is None else str(g) for s, g in left.items()})
  lines.append("")
  for a, b in itertools.combinations(runs, 2):
    for when in whens:
      if min(len(values[a, when]), len(values[b, when])) >= 2:
        c = compare(values[a, when], values[b, when])
        n = f"{len(values[a, when])} and {len(values[b, when])} seeds"
        lines.append(f"- {a} against {b}, at {when} ({n}): U {c.u:g}, p {c.p:.2g}, effect {c.effect:+.2f}")
  return "\n".join(lines)
