"""``warpevo-inspect RUN.mcap``: what a run log holds — channels, message counts, config, versions, final
summary — also for a log cut short by a crash (it says how far it got). ``--csv FILE`` (``-`` for stdout)
exports the per-generation table.

``warpevo-inspect RUN_DIR``: the run's replications side by side — generations, steps against the budget,
training seconds, best post-evaluation fitness, the training episodes' mean return per commanded behaviour
over its last ``--window`` generations — and, for an unfinished run, the training time each still needs at
its pace over those generations (the replications run side by side, so the run
needs its slowest's). ``--steps N``: the replications as they stood at N steps — each one's generations,
best post-evaluation fitness and returns by behaviour as logged by then (warpevo-report ``--steps``' numbers,
one replication a line); one that has not got there is named."""

from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path

import numpy as np

from warpevo.config import at_limit
from warpevo.envs import BEHAVIOURS
from warpevo.log.reader import RunRecord, read

COLUMNS = (
  "generation",
  "steps",
  "fitness_best",
  "fitness_mean",
  "fitness_centroid",
  "post_fitness",
  "best_fitness",
  "best_post_fitness",
  "length_mean",
  "failed",
  "ls_limit",
)


def rows(rec: RunRecord) -> list[dict]:
  out = []
  for g in rec.generations:
    row = {k: g.get(k) for k in COLUMNS}
    for i, r in enumerate(g.get("returns_by_behaviour", [])):
      row[f"return_behaviour_{i + 1}"] = r
    for k, v in g.get("term_sums", {}).items():
      row[f"term_{k}"] = v
    for k, v in g.get("reasons", {}).items():
      row[f"reason_{k}"] = v
    for k, v in g.get("wall", {}).items():
      row[f"wall_{k}"] = v
    out.append(row)
  return out


def describe(rec: RunRecord) -> str:
  lines = [f"file: {rec.path}"]
  if rec.complete:
    lines.append("status: complete")
  else:
    last = latest(rec)["generation"]
    why = rec.truncated or "no /summary message (the run did not finish)"
    lines.append(f"status: incomplete after generation {last} ({why})")
  lines.append("channels:")
  for topic, n in rec.counts.items():
    lines.append(f"  {topic:<14} {rec.schemas.get(topic, '?'):<26} {n} messages")
  if rec.run:
    c = rec.config
    lines.append(f"replication: {rec.run['replication']} (seed {rec.run['seed']}), {rec.run['nparam']} parameters, {rec.run['nobs']} inputs")
    lines.append(
      f"condition: env={c['env']['name']} network={c['network']['type']}"
      + (f" ({c['network']['split']})" if c["network"]["type"] == "gated" else "")
      + f" strategy={c['strategy']['name']}"
    )
    lines.append("config: " + " ".join(f"{k}={v}" for k, v in c["es"].items()) + f" budget_steps={c['budget_steps']} max_generations={c['max_generations']}")
    lines.append("versions: " + " ".join(f"{k}={v}" for k, v in rec.run["versions"].items()))
  if rec.summary:
    s = rec.summary
    lines.append(
      f"summary: best fitness {s['best_fitness']}, best post-evaluation {s['best_post_fitness']} (generation {s['best_post_generation']}), {s['steps']} steps, {s['generations']} generations, {s['wall_time']:.1f} s"
    )
  elif rec.generations:
    g = rec.generations[-1]
    lines.append(f"last generation: {g['generation']}, {g['steps']} steps, best post-evaluation so far {rec.best_post_fitness}")
  return "\n".join(lines)


def latest(rec: RunRecord) -> dict:
  """Where a replication stands — generation, steps, training seconds: its last generation's, else its last
  checkpoint's (a stub of one already at its limit logs no generation when resumed, e.g. a device segment's
  second call), else none yet."""
  if rec.generations:
    g = rec.generations[-1]
    return {"generation": g["generation"], "steps": g["steps"], "wall": g["wall"]["total"]}
  if rec.checkpoints:
    c = rec.checkpoints[-1]
    return {"generation": c["generation"], "steps": c["steps"], "wall": c["wall_time"]}
  return {"generation": 0, "steps": 0, "wall": 0.0}


def pace(rec: RunRecord, window: int) -> tuple[float, float] | None:
  """(steps per training second, seconds per generation) over the last `window` generations; None with fewer
  than two generations logged."""
  g = rec.generations[-(window + 1) :]
  if len(g) < 2:
    return None
  seconds = g[-1]["wall"]["total"] - g[0]["wall"]["total"]
  return (g[-1]["steps"] - g[0]["steps"]) / seconds, seconds / (g[-1]["generation"] - g[0]["generation"])


def to_go(rec: RunRecord, window: int) -> float | None:
  """Training seconds a replication still needs to reach its step budget (or its generation limit, if
  nearer) at its recent pace; 0 once finished or at a limit, None when the pace is unknown."""
  if status(rec) != "running":
    return 0.0
  p = pace(rec, window)
  if p is None:
    return None
  last, c = latest(rec), rec.config
  seconds = max(0.0, (c["budget_steps"] - last["steps"]) / p[0])
  if c["max_generations"] is not None:
    seconds = min(seconds, max(0, c["max_generations"] - last["generation"]) * p[1])
  return seconds


def status(rec: RunRecord) -> str:
  """finished (its summary is logged); at budget or at max gen (its limit is reached, and it waits for the
  batch's other replications, whose job writes every summary at once); or running."""
  if rec.complete:
    return "finished"
  last, c = latest(rec), rec.config
  if at_limit(last, c):
    return "at budget" if last["steps"] >= c["budget_steps"] else "at max gen"
  return "running"


LEARNED = f"{'best post':>10} " + " ".join(f"{f'return b{b + 1}':>9}" for b in range(BEHAVIOURS))


def learned(rec: RunRecord, window: int) -> str:
  """The cells under LEARNED: best post-evaluation fitness and the return per behaviour over the last `window`
  generations ('-' where there is none)."""
  post = rec.best_post_fitness
  by = " ".join(f"{'-' if np.isnan(r) else f'{r:.1f}':>9}" for r in rec.returns_by_behaviour(window))
  return f"{'-' if post is None else f'{post:.1f}':>10} {by}"


def progress(recs: list[RunRecord], window: int) -> str:
  """One line per replication and a total: where the run stands, what it has learned per behaviour and how
  long it still needs."""
  budget = recs[0].config["budget_steps"]
  lines = [f"{'seed':>5} {'status':>10} {'generations':>11} {'steps':>12} {'of budget':>9} {'training s':>10} {LEARNED} {'steps/s':>8} {'s to go':>8}"]
  remaining = []
  for rec in recs:
    last = latest(rec)
    p, left = pace(rec, window), to_go(rec, window)
    remaining.append(left)
    lines.append(
      f"{rec.run['seed'] if rec.run else '?':>5} {status(rec):>10} {last['generation']:>11} {last['steps']:>12} "
      f"{last['steps'] / budget:>9.1%} {last['wall']:>10.1f} {learned(rec, window)} "
      f"{'-' if p is None else f'{p[0]:.0f}':>8} {'-' if left is None else f'{left:.0f}':>8}"
    )
  steps = sum(latest(r)["steps"] for r in recs)
  total = f"all {len(recs)}: {steps} steps of {budget * len(recs)} ({steps / (budget * len(recs)):.1%})"
  if all(r.complete for r in recs):
    return "\n".join(lines + [total + "; finished"])
  known = [x for x in remaining if x is not None]
  more = f"; at the pace of each one's last {window} generations the slowest needs {max(known):.0f} s more" if known else ""
  return "\n".join(lines + [total + more])


def as_at(recs: list[RunRecord], window: int, steps: int) -> str:
  """One line per replication as it stood at `steps` (its generations after them left out), and the
  replications that have not got there."""
  lines = [
    RunRecord.at_steps_note(steps),
    f"{'seed':>5} {'generations':>11} {'steps':>12} {LEARNED}",
  ]
  short = []
  for rec in recs:
    seed = rec.run["seed"] if rec.run else "?"
    cut = rec.at_steps(steps)
    if cut is None:
      short.append(f"{seed} ({latest(rec)['steps']} steps)")
      continue
    last = cut.generations[-1]
    lines.append(f"{seed:>5} {last['generation']:>11} {last['steps']:>12} {learned(cut, window)}")
  return "\n".join(lines + ([f"not there yet: seed {', '.join(short)}"] if short else []))


def main(argv: list[str] | None = None) -> int:
  p = argparse.ArgumentParser(prog="warpevo-inspect", description=__doc__)
  p.add_argument("run", help="a seed_<seed>.mcap file, or a run dir (its replications side by side)")
  p.add_argument("--csv", metavar="FILE", help="write the per-generation table as CSV (- for stdout; one log only)")
  p.add_argument("--window", type=int, default=150, help="generations over which a run dir's pace and returns by behaviour are taken (default 150)")
  p.add_argument("--steps", type=int, help="a run dir's replications as they stood at this many steps (a run in progress, a common budget)")
  a = p.parse_args(argv)
  if a.steps is not None and a.steps < 1:
    print(f"warpevo-inspect: error: --steps={a.steps} must be >= 1", file=sys.stderr)
    return 2
  if Path(a.run).is_dir():
    return _run_dir(a.run, a.csv, a.window, a.steps)
  if a.steps is not None:
    print(f"warpevo-inspect: error: --steps needs a run dir, not the one log {a.run!r} (its --csv has every generation's steps)", file=sys.stderr)
    return 2
  try:
    rec = read(a.run)
  except OSError as e:
    print(f"warpevo-inspect: error: cannot read {a.run!r}: {e.strerror}", file=sys.stderr)
    return 2
  if rec.run is None:
    print(f"warpevo-inspect: error: {a.run!r} is not a readable warpevo run log ({rec.truncated})", file=sys.stderr)
    return 2
  if a.csv:
    table = rows(rec)
    fields = list(dict.fromkeys(k for r in table for k in r))
    out = sys.stdout if a.csv == "-" else open(a.csv, "w", newline="")
    w = csv.DictWriter(out, fieldnames=fields)
    w.writeheader()
    w.writerows(table)
    if out is not sys.stdout:
      out.close()
  if a.csv != "-":
    print(describe(rec))
  return 0


def _run_dir(run_dir: str, csv_file: str | None, window: int, steps: int | None) -> int:
  if csv_file:
    print(f"warpevo-inspect: error: --csv needs one seed_<seed>.mcap log, not the run dir {run_dir!r}", file=sys.stderr)
    return 2
  if window < 1:
    print(f"warpevo-inspect: error: --window={window} must be >= 1", file=sys.stderr)
    return 2
  paths = sorted(Path(run_dir).glob("seed_*.mcap"), key=lambda q: int(q.stem.split("_")[1]) if q.stem.split("_")[1].isdigit() else 0)
  recs = [read(str(q)) for q in paths]
  recs = [r for r in recs if r.run is not None]
  if not recs:
    print(f"warpevo-inspect: error: {run_dir!r} holds no readable seed_<seed>.mcap run logs", file=sys.stderr)
    return 2
  print(progress(recs, window) if steps is None else as_at(recs, window, steps))
  return 0


if __name__ == "__main__":
  sys.exit(main())
