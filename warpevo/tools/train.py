"""``warpevo-train``: the Hydra app that evolves controllers (see warpevo/conf/ and warpevo/config.py).

Each job of a run or sweep is composed, checked and handed to ``warpevo.job`` (``run``, or with
together=true ``Job`` and ``drive`` over all of them); here are what a sweep needs around that — jobs that
fail or are stopped without costing the others, a run dir's resume, the exit code.
"""

from __future__ import annotations

import contextlib
import sys
from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from hydra.experimental.callback import Callback
from hydra.types import RunMode
from omegaconf import DictConfig

from .. import rundir
from ..cli import check_overrides, located, search_dirs
from ..conf import CONF_DIR
from ..config import Config, register, to_config, validate
from ..job import STOPPED, Job, TrainingFailed, drive, run
from ..stop import STOP

register()
FAILED_JOBS: list[str] = []  # multirun jobs that failed, reported after the sweep
WORKERS_STOPPED: list[str] = []  # those of a launcher's job processes, from their run dirs' stopped.txt
STOPPED_FILE = "stopped.txt"  # a job process's stop line, for the launching process to report
IN_MAIN = False  # whether this process runs warpevo-train's main (not a launcher's job process)
# together=true: the sweep's jobs (config, device, run dir, records, number, error file, name, log name), run after it
TOGETHER: list[tuple[Config, str, str, dict | None, int, Path, str, str]] = []
BASIC_LAUNCHER = "hydra._internal.core_plugins.basic_launcher.BasicLauncher"


class FailureReport(Callback):
  """After a sweep (in the launching process, whatever the launcher): collect the jobs' error.txt files."""

  def on_multirun_end(self, config: DictConfig, **kwargs) -> None:
    for name, into in (("error.txt", FAILED_JOBS), (STOPPED_FILE, WORKERS_STOPPED)):
      for path in sorted(Path(config.hydra.sweep.dir).glob(f"*/{name}"), key=lambda p: int(p.parent.name) if p.parent.name.isdigit() else 0):
        into.append(f"job {path.parent.name} ({path.parent}): {path.read_text().strip()}")


def _task(dcfg: DictConfig) -> None:
  """One job, with the clean stop installed also where a launcher runs it in a process of its own; there a
  stop's line is left in the run dir (stopped.txt) for the launching process to report. A module-level
  function, so that launchers pickle it by name: their job processes then use this module's STOP."""
  hc = HydraConfig.get()
  stopped_file = Path(hc.runtime.output_dir, STOPPED_FILE)
  with contextlib.suppress(OSError):
    stopped_file.unlink(missing_ok=True)  # from an earlier stop of this job
  before = len(STOPPED)
  with STOP.handled():
    _job(dcfg, hc)
  if len(STOPPED) > before and not IN_MAIN:
    with contextlib.suppress(OSError):
      stopped_file.write_text(STOPPED[-1] + "\n")


_app = hydra.main(config_path=CONF_DIR, config_name="config", version_base="1.3")(_task)


def _job(dcfg: DictConfig, hc) -> None:
  cfg = located(to_config(dcfg), search_dirs(list(hc.searchpath)))
  if STOP.signum is not None:  # a sweep's later jobs, after a signal stopped an earlier one
    STOPPED.append(f"job {hc.job.num} ({' '.join(hc.overrides.task)}) not started: {STOP.name} received")
    print(f"warpevo-train: {STOPPED[-1]}", file=sys.stderr, flush=True)
    return
  error_file = Path(hc.runtime.output_dir, "error.txt")
  out_dir, job = hc.runtime.output_dir, hc.job.num if hc.mode == RunMode.MULTIRUN else 0
  try:
    from .. import resume

    error_file.unlink(missing_ok=True)  # from an earlier sweep into the same dir
    records = None
    state = rundir.NOTHING if cfg.resume else rundir.holds(out_dir)
    if cfg.resume:
      records = resume.load(cfg.resume, restartable=True)
      todo, out_dir = resume.resolve(records, list(hc.overrides.task), cfg.resume_force), cfg.resume
    elif state == rundir.NOTHING:
      todo = cfg
    elif not cfg.auto_resume:
      raise ValueError(rundir.refusal(out_dir, state))
    elif state == rundir.FINISHED:
      print(f"warpevo-train: {rundir.finished_note(out_dir)}", flush=True)
      return
    elif state == rundir.UNTRAINED:  # a requeued job that had trained nothing: start it afresh
      print(f"warpevo-train: {out_dir!r} holds a run stopped before its first checkpoint: starting it afresh", flush=True)
      for p in rundir.run_logs(out_dir):
        p.unlink()
      todo = cfg
    else:
      records = resume.load(out_dir, restartable=True)  # a requeued job: continue where it was stopped
      todo = resume.resolve(records, [], False)
    if cfg.together and hc.mode == RunMode.MULTIRUN:
      if hc.launcher._target_ != BASIC_LAUNCHER:
        raise ValueError(f"together=true runs the jobs in this process: it needs Hydra's basic launcher, not {hc.launcher._target_}")
      from ..device import resolve

      validate(todo)
      TOGETHER.append((todo, resolve(todo.device, job), out_dir, records, job, error_file, " ".join(hc.overrides.task), hc.job.name))
    else:
      run(todo, out_dir, records, job, hc.job.name)
  except Exception as e:
    if isinstance(e, OSError):  # a full or read-only disk: what was checkpointed stays
      e = TrainingFailed(f"{e.strerror or e} ({e.filename or out_dir}); {rundir.how_to_go_on(out_dir)}")
    if hc.mode != RunMode.MULTIRUN:
      if isinstance(e, (ValueError, TrainingFailed)):
        print(f"warpevo-train: error: {e}", file=sys.stderr)
        raise SystemExit(2 if isinstance(e, ValueError) else 1) from None
      raise
    # One job's failure must not cost the others their results: note it in its dir and go on.
    _note_failure(error_file, hc.job.num, " ".join(hc.overrides.task), e)


def _note_failure(error_file: Path, job: int, name: str, e: Exception) -> str:
  """Writes a failed sweep job's one-line error into its dir's error.txt and says so; returns the line."""
  line = f"{type(e).__name__}: {e}".splitlines()[0]
  with contextlib.suppress(OSError):  # a full disk: the line still reaches the terminal
    error_file.write_text(line + "\n")
  print(f"warpevo-train: job {job} ({name}) failed: {line}", file=sys.stderr)
  return line


def _run_together() -> None:
  """The jobs a together=true sweep collected, driven side by side (those whose physics match in one
  batch: ``Runner.together``); one job's failure is noted in its dir (error.txt) and reported, the others
  go on."""
  from ..trainer import Runner

  collected = list(TOGETHER)
  TOGETHER.clear()
  runners = Runner.together([(cfg, device) for cfg, device, *_ in collected])
  entries: dict[Job, tuple[Path, str]] = {}  # a Job hashes by identity
  dropped: set[Job] = set()

  def noted(job: int, f: Path, name: str, e: Exception) -> None:
    line = _note_failure(f, job, name, e)
    FAILED_JOBS.append(f"job {job} ({f.parent}): {line}")  # as FailureReport lists the sweep's error files

  def failed(j: Job, e: Exception) -> None:
    noted(j.job, *entries[j], e)
    dropped.add(j)

  for (cfg, _, out_dir, records, job, f, name, log_name), runner in zip(collected, runners):
    try:
      entries[Job(cfg, out_dir, records, job, label=f"[job {job}] ", runner=runner, log_name=log_name)] = (f, name)
    except Exception as e:
      runner.drain()  # its replications may share a batch with the others': they must not train unlogged
      noted(job, f, name, e)
  for j in list(entries):  # once all are restored: a shared batch is built knowing every run's done replications
    try:
      j.ready()
    except Exception as e:
      j.runner.drain()
      failed(j, e)
  drive([j for j in entries if j not in dropped], on_error=failed)
  for j in entries:
    if j not in dropped:
      try:
        j.finish()
      except Exception as e:
        failed(j, e)


def main() -> None:
  try:
    cfg = check_overrides(sys.argv[1:])
    note = rundir.guard(sys.argv[1:], cfg.resume, cfg.auto_resume)
  except ValueError as e:  # UsageError and the run-dir guard's refusal
    print(f"warpevo-train: error: {e}", file=sys.stderr)
    raise SystemExit(2) from None
  if note:
    print(f"warpevo-train: {note}", flush=True)
    return
  resume_dir = next((a.split("=", 1)[1] for a in sys.argv[1:] if a.startswith("resume=")), None)
  multirun = any(a in ("-m", "--multirun") for a in sys.argv[1:])
  if resume_dir and not multirun and not any(a.startswith("hydra.run.dir=") for a in sys.argv):
    sys.argv += [f"hydra.run.dir={resume_dir}", "hydra.output_subdir=null"]  # continue in place, keep its .hydra/
  elif resume_dir and multirun:
    sys.argv += ["hydra.output_subdir=null"]  # each job continues in its resume dir; the sweep dir gets no job configs
  global IN_MAIN
  IN_MAIN = True
  with STOP.handled():
    _app()
    if TOGETHER:
      _run_together()
  for jobs, what in ((FAILED_JOBS, "failed (the others' results are complete)"), (WORKERS_STOPPED, "stopped by a signal, checkpointed and unfinished")):
    if jobs:
      print(f"warpevo-train: {len(jobs)} job(s) {what}:", file=sys.stderr)
      for job in jobs:
        print(f"  {job}", file=sys.stderr)
  if STOP.signum is not None and (STOPPED or WORKERS_STOPPED):
    raise SystemExit(128 + STOP.signum)
  if FAILED_JOBS or WORKERS_STOPPED:
    raise SystemExit(1)
