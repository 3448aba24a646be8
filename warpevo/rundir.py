"""A directory that holds a run is written only by that run.

``holds`` says what a run directory holds; ``guard`` runs before Hydra creates or writes anything: a fresh
run into a directory that holds one is refused, ``auto_resume=true`` on a finished one does nothing, and a
run stopped before its first checkpoint (nothing trained) may start again with ``auto_resume=true``.
"""

from __future__ import annotations

from pathlib import Path

from .log.reader import read

NOTHING, FINISHED, UNFINISHED, UNTRAINED = "nothing", "finished", "unfinished", "untrained"


def run_logs(run_dir: str | Path) -> list[Path]:
  return sorted(Path(run_dir).glob("seed_*.mcap"))


def holds(run_dir: str | Path) -> str:
  """NOTHING (no run logs), FINISHED (summary.json), UNTRAINED (readable run logs, none with a checkpoint:
  it stopped in its first generations) or UNFINISHED (anything else: a checkpoint to continue from, or a
  log that is no readable warpevo log, which ``resume=`` then names)."""
  d = Path(run_dir)
  if (d / "summary.json").exists():
    return FINISHED
  logs = run_logs(d)
  if not logs:
    return NOTHING
  records = [read(str(p)) for p in logs]
  return UNFINISHED if any(r.run is None or r.checkpoints for r in records) else UNTRAINED


def refusal(run_dir: str, state: str) -> str:
  """The one line refusing a fresh run into ``run_dir``, which holds a run in ``state``."""
  if state == UNTRAINED:
    return f"{run_dir!r} holds a run stopped before its first checkpoint; start it again with auto_resume=true, or choose a new directory"
  if state == FINISHED:
    return f"{run_dir!r} holds a finished run (summary.json); extend it with resume={run_dir} budget_steps=..., or choose a new directory"
  return f"{run_dir!r} holds an unfinished run; continue it with resume={run_dir}, or choose a new directory"


def how_to_go_on(run_dir: str) -> str:
  """What to do with ``run_dir`` after its run stopped on an error (a full disk), by what it holds."""
  try:
    state = holds(run_dir)
  except OSError:  # unreadable now; its checkpoints may still be there
    state = UNFINISHED
  if state == NOTHING:
    return "nothing was written: run it again once the directory can be written"
  if state == UNTRAINED:
    return "nothing was checkpointed yet: start it again with auto_resume=true"
  if state == FINISHED:
    return "the run had finished"
  return f"its checkpoints are kept: continue with resume={run_dir}"


def finished_note(run_dir: str) -> str:
  return f"{run_dir!r} holds a finished run (summary.json): nothing to do (to extend it: resume={run_dir} budget_steps=...)"


def job_dirs(args: list[str]) -> tuple[list[str], bool]:
  """The existing run directories the command line names (``hydra.run.dir``, or the job dirs under
  ``hydra.sweep.dir`` of a multirun) and whether it is a multirun. A default (timestamped) dir is new."""
  multirun = any(a in ("-m", "--multirun") for a in args)
  key = "hydra.sweep.dir=" if multirun else "hydra.run.dir="
  given = next((a[len(key) :] for a in args if a.startswith(key)), None)
  if given is None or not Path(given).is_dir():
    return [], multirun
  if not multirun:
    return [given], False
  return [str(p) for p in sorted(Path(given).iterdir()) if p.is_dir()], True


def guard(args: list[str], resume: str | None, auto_resume: bool) -> str | None:
  """ValueError (one line) when the command would write a run into a directory holding another; the note
  to print instead of running when ``auto_resume`` finds the one run finished; else None."""
  if resume:
    return None  # resume= continues the run it names, in place
  dirs, multirun = job_dirs(args)
  for d in dirs:
    state = holds(d)
    if state != NOTHING and not auto_resume:
      raise ValueError(refusal(d, state))
    if state == FINISHED and not multirun:
      return finished_note(d)
  return None
