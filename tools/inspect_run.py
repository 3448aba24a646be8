"""``warpevo-inspect RUN.mcap``: what a run log holds — channels, message counts, config, versions, final
summary — also for a log cut short by a crash (it says how far it got). ``--csv FILE`` (``-`` for stdout)
exports the per-generation table."""

from __future__ import annotations

import argparse
import csv
import sys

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
    last = rec.generations[-1]["generation"] if rec.generations else 0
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
    lines.append(f"last generation: {g['generation']}, {g['steps']} steps, best post-evaluation so far {g['best_post_fitness']}")
  return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
  p = argparse.ArgumentParser(prog="warpevo-inspect", description=__doc__)
  p.add_argument("run", help="a seed_<seed>.mcap file")
  p.add_argument("--csv", metavar="FILE", help="write the per-generation table as CSV (- for stdout)")
  a = p.parse_args(argv)
  try:
    rec = read(a.run)
  except OSError as e:
    print(f"warpevo-inspect: error: cannot read {a.run!r}: {e.strerror}", file=sys.stderr)
    return 2
  if rec.run is None:
    print(f"warpevo-inspect: error: {a.run!r} is not a warpevo run log ({rec.truncated})", file=sys.stderr)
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


if __name__ == "__main__":
  sys.exit(main())
