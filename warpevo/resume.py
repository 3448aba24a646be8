"""``warpevo-train resume=RUN_DIR``: continue a run from its last checkpoints.

The resumed run takes the config logged by the run itself; overrides on the resume command line may change
only what cannot change results so far (``RESUMABLE``: output, device, check cadence, overlap, streams, sharing, together, and the budget or
generation limit, to extend or end a run — also a finished one). Any other change is refused, unless
``resume_force=true``. A key the run's log predates reads as its default: every key added to the config
keeps, at its default, what warpevo did before it existed, so an older run resumes unchanged.
Each replication restarts from its own last checkpoint; its log is rewritten up to that generation and
continued (see warpevo.log.writer.continue_log).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

from omegaconf import OmegaConf

from .config import GROUPS, Config, to_config
from .log.reader import RunRecord, read

RESUMABLE = {
  "quiet",
  "device",
  "checkpoint_every",
  "rollout.check_every",
  "rollout.graph",
  "rollout.streams",
  "rollout.overlap",
  "rollout.share",
  "together",
  "budget_steps",
  "max_generations",
  "max_failed_generations",
  "wall_limit",
  "resume",
  "resume_force",
  "auto_resume",
}


def flat(d: dict, prefix: str = "") -> dict:
  """A nested config as one level of dotted keys (``{"es": {"lr": 0.01}}`` → ``{"es.lr": 0.01}``)."""
  out: dict = {}
  for k, v in d.items():
    if isinstance(v, dict):
      out |= flat(v, prefix + k + ".")
    else:
      out[prefix + k] = v
  return out


def finished(run_dir: str) -> bool:
  return (Path(run_dir) / "summary.json").exists()


def load(run_dir: str, who: str = "resume", restartable: bool = False) -> dict[int, RunRecord]:
  """The run's logs by seed; ValueError (one line, starting ``who=RUN_DIR``) when there is nothing to resume.
  ``restartable``: a replication stopped before its first checkpoint is kept (training restarts it from
  scratch) as long as another has a checkpoint."""
  d = Path(run_dir)
  if not d.is_dir():
    raise ValueError(f"{who}={run_dir!r}: no such directory")
  paths = sorted(d.glob("seed_*.mcap"))
  if not paths:
    raise ValueError(f"{who}={run_dir!r}: no seed_*.mcap run logs there")
  records = {}
  for p in paths:
    rec = read(str(p))
    if rec.run is None:
      raise ValueError(f"{who}={run_dir!r}: {p.name} is not a readable warpevo log ({rec.truncated})")
    if not rec.checkpoints and not restartable:
      raise ValueError(f"{who}={run_dir!r}: {p.name} holds no checkpoint yet (the run stopped in its first generations)")
    records[rec.run["seed"]] = rec
  if not any(rec.checkpoints for rec in records.values()):
    raise ValueError(
      f"{who}={run_dir!r}: nothing was trained yet (the run stopped before its first checkpoint); start it again with its command and auto_resume=true"
    )
  return records


def resolve(records: dict[int, RunRecord], overrides: list[str], force: bool) -> Config:
  """The config to resume with: the logged one plus the allowed overrides."""
  logged = next(iter(records.values())).config
  for rec in records.values():
    if rec.config != logged:
      raise ValueError(f"resume: {rec.path} was written with another config than its siblings")
  dotlist = []
  for o in overrides:
    key = o.split("=", 1)[0].lstrip("+~")
    if key in GROUPS:
      raise ValueError(f"resume: {key}= cannot change on resume (the run's own {key} is used); override keys instead")
    if not key.startswith("hydra."):
      dotlist.append(o.lstrip("+"))
  merged = OmegaConf.merge(OmegaConf.structured(Config), logged, OmegaConf.from_dotlist(dotlist))
  cfg = to_config(merged)
  new, old = flat(dataclasses.asdict(cfg)), flat(dataclasses.asdict(Config())) | flat(logged)
  changed = [k for k in new if k not in RESUMABLE and new[k] != old[k]]
  run_dir = str(Path(next(iter(records.values())).path).parent)
  if finished(run_dir) and not any(new[k] != old[k] for k in ("budget_steps", "max_generations")):
    raise ValueError(f"resume={run_dir!r}: the run already finished (summary.json is there); raise max_generations or budget_steps to extend it")
  if changed and not force:
    k = changed[0]
    raise ValueError(
      f"resume: {k}={new[k]} differs from the run's {k}={old[k]} and would change its results; resumable keys: {', '.join(sorted(RESUMABLE - {'resume', 'resume_force'}))} (or resume_force=true)"
    )
  seeds = {cfg.seed + k for k in range(cfg.replications)}
  if set(records) != seeds:
    raise ValueError(f"resume: the run has logs for seeds {sorted(records)}; its config needs {sorted(seeds)}")
  return cfg
