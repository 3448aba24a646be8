"""One run in training: ``Job`` (its replications' runner, logs, checkpoints and progress line), ``drive``
(the loop that advances jobs side by side), and ``run`` / ``train``, one run from start to end.

Writes into the run directory one MCAP log per replication (``seed_<seed>.mcap``) and, at the end,
``summary.json`` (written atomically: its presence means the run finished). ``warpevo-train``
(warpevo/tools/train.py) is the Hydra app around it.
"""

from __future__ import annotations

import json
import os
import platform
import time
from collections.abc import Sequence

import numpy as np

from . import checkpoint, files, progress, rundir
from .cli import check_overrides
from .config import Config, done_fraction, to_dict, validate
from .log.episode import write_episode
from .log.writer import RunLog, continue_log
from .messages import LOG_NAME, RunMessages
from .stop import STOP

STOPPED: list[str] = []  # the lines of the runs a signal left unfinished in this process (see warpevo.stop)


def versions(device: str) -> dict:
  """What each log's /run message records of the software and the device a run trained on."""
  import mujoco
  import mujoco_warp
  import warp as wp

  from . import __version__

  return {
    "warpevo": __version__,
    "warp": wp.__version__,
    "mujoco": mujoco.__version__,
    "mujoco_warp": mujoco_warp.__version__,
    "numpy": np.__version__,
    "python": platform.python_version(),
    "device": device,
    "device_name": wp.get_device(device).name,
  }


def _with_limits(messages: list[tuple[str, int, dict]], cfg: Config) -> list[tuple[str, int, dict]]:
  """A resumed log's messages with its /run config set to the step budget and generation limit the run now
  runs to (a resume may extend or end it), so that readers — inspect, report, the next resume — see where it
  ends. Other resumable keys (device, streams, wall_limit, …) stay as first logged: they do not change results."""
  limits = {"budget_steps": cfg.budget_steps, "max_generations": cfg.max_generations}
  return [(t, at, d | {"config": d["config"] | limits} if t == "/run" else d) for t, at, d in messages]


def run(cfg: Config, out_dir: str, records: dict | None = None, job: int = 0, log_name: str = LOG_NAME) -> list[dict]:
  """Trains cfg.replications replications into out_dir; returns their summaries. With ``records`` (the
  run's logs by seed, see warpevo.resume), continues each replication from its last checkpoint. Its
  messages also go to ``out_dir/<log_name>.log``."""
  j = Job(cfg, out_dir, records, job, log_name=log_name)
  try:
    j.ready()
    drive([j])
    return j.finish()
  except OSError:
    j.abandon()
    raise


def train(config: Config | Sequence[str] = (), out_dir: str | None = None) -> list[dict]:
  """Trains one run from Python as ``warpevo-train`` does (``warpevo.train``): ``config`` a Config or the
  command's overrides (``["env=ant", "seed=3", "replications=4"]``; no sweep, no ``hydra.*`` but
  ``hydra.searchpath`` for robots of one's own), into
  ``out_dir`` (by default a new ``runs/<date>/<time>``); returns each replication's summary (as summary.json
  holds them). Bad values and a directory that holds another run are refused before anything is written,
  with the command's one-line message (ValueError); ``resume=`` stays the command's."""
  if isinstance(config, Config):
    cfg = config
  else:
    args = list(config)
    own = ("-m", "--multirun")
    if bad := next((a for a in args if a in own or (a.startswith(("hydra.", "resume=")) and not a.startswith("hydra.searchpath="))), None):
      raise ValueError(f"warpevo.train runs one new run: {bad!r} is warpevo-train's (sweeps, hydra.*, resume=); give the directory as out_dir")
    cfg = check_overrides(args)
  out_dir = out_dir or time.strftime("runs/%Y-%m-%d/%H-%M-%S")
  if (state := rundir.holds(out_dir)) != rundir.NOTHING:
    raise ValueError(rundir.refusal(out_dir, state))
  return run(cfg, out_dir)


class TrainingFailed(RuntimeError):
  """A run stopped short of its end for a reason its user can fix — episodes that keep failing, a disk that
  is full or read-only — with its run dir left to continue from; its message is the one line shown (exit 1)."""


class Job:
  """One run in training: its runner (trainers), logs, checkpoints and progress line. ``ready`` builds its
  batch, ``drive`` advances it, ``finish`` writes its ending."""

  def __init__(self, cfg: Config, out_dir: str, records: dict | None = None, job: int = 0, label: str = "", runner=None, log_name: str = LOG_NAME):
    """``runner``: its replications, built for it (``Runner.together``); by default a Runner of its own.
    ``log_name``: its messages' file in out_dir, without ".log" (Hydra's job name)."""
    from .device import resolve
    from .trainer import Runner

    validate(cfg)
    self.cfg, self.out_dir, self.job, self.label, self.resumed = cfg, out_dir, job, label, records is not None
    self.stop_reason: str | None = None  # why it drains, once it does: the wall limit, a signal or a failure
    self.failure: str | None = None  # a replication's generations failed max_failed_generations times in a row
    self.device = device = resolve(cfg.device, job)
    os.makedirs(out_dir, exist_ok=True)
    self.messages = RunMessages(out_dir, log_name, cfg.quiet, label)
    if records is not None and os.path.exists(os.path.join(out_dir, "summary.json")):
      os.remove(os.path.join(out_dir, "summary.json"))  # an extended run: its old summary no longer holds
    self.started = time.perf_counter()
    self.runner = runner = Runner(cfg, device) if runner is None else runner
    self.info = versions(device)
    self.logs: dict[int, RunLog] = {}
    try:
      self._open_logs(records)
    except OSError:
      self.abandon()
      raise
    # Replications keep their own pace, so a step completes the generations of some of them: one progress
    # line each time the slowest replication still training completes one, from every replication's latest.
    self.latest: dict[int, tuple] = {}
    self.shown: float = 0.0
    self.checkpointed = {rep.seed: _progress_mark(rep) if rep.state.generation > 0 else (-1, -1) for rep in runner.reps}
    self.frac0 = {r.seed: done_fraction(r.state.steps, r.state.generation, cfg.budget_steps, cfg.max_generations) for r in runner.reps}
    self.training_started = 0.0  # set by ready

  def _open_logs(self, records: dict | None) -> None:
    """A new log for each fresh replication (and each stopped before its first checkpoint); the others
    restored from their last checkpoint, their logs continued from it."""
    cfg, out_dir, info = self.cfg, self.out_dir, self.info
    trainer = self.runner.trainers[0]  # for what all trainers share: model, network, env
    logs = self.logs
    for rep in self.runner.reps:
      path = os.path.join(out_dir, f"seed_{rep.seed}.mcap")
      rec = records.get(rep.seed) if records is not None else None
      if rec is None or not rec.checkpoints:  # a fresh replication, or one stopped before its first checkpoint
        logs[rep.seed] = RunLog(path)
        logs[rep.seed].write(
          "/run",
          {
            "config": to_dict(cfg),
            "versions": info,
            "replication": rep.seed - cfg.seed,
            "seed": rep.seed,
            "nparam": trainer.net.nparam,
            "nobs": trainer.net.nin,
            "terms": list(trainer.env.terms),
          },
        )
      else:
        rep.restore(checkpoint.from_message(rec.checkpoints[-1], rep.state))
        rep.state.training = not rep.out_of_budget()  # a raised budget or generation limit extends a finished replication
        logs[rep.seed] = continue_log(path, _with_limits(rec.messages, cfg), rep.state.generation)
        logs[rep.seed].metadata(
          "warpevo.resume", {"from_generation": rep.state.generation, "budget_steps": cfg.budget_steps, "max_generations": cfg.max_generations}
        )
      logs[rep.seed].metadata("warpevo", info)
      logs[rep.seed].flush()

  def abandon(self) -> None:
    """Closes its logs as a kill would leave them, after a write failed: what was flushed stays readable."""
    for log in self.logs.values():
      log.abandon()
    self.messages.close()

  def ready(self) -> None:
    """Builds its batches — after every run that shares them has restored its replications, so that those
    already done get narrow slots (warpevo.trainer.Trainer.rollout) — prints its header and starts its
    training clocks (the build is not training time)."""
    cfg, runner = self.cfg, self.runner
    nworld = runner.nworld
    for rep in runner.reps:
      rep.started = time.perf_counter() - rep.state.wall_time
    resumed = f", resumed at generation {min(r.state.generation for r in runner.reps)}" if self.resumed else ""
    streams = "" if cfg.rollout.streams == 1 else f" in {len(runner.trainers)} streams"
    streams += "" if runner.runs == 1 else f" shared by {runner.runs} runs"
    self.messages.say(
      f"warpevo: {cfg.env.name} {cfg.network.type} {cfg.strategy.name} × {cfg.replications} on {self.info['device_name']} ({self.device}), {nworld} worlds{streams} → {self.out_dir}{resumed}"
    )
    self.training_started = time.perf_counter()

  @property
  def running(self) -> bool:
    return self.runner.running

  def stop(self, reason: str) -> None:
    """Starts no new generation from now on; the running ones finish, then ``finish`` checkpoints."""
    self.stop_reason = self.stop_reason or reason
    self.runner.drain()

  def record(self, done: list) -> None:
    """Logs the generations some replications completed (checkpointing on schedule), prints progress and
    starts the drain once the wall limit is reached."""
    cfg, reps = self.cfg, self.runner.reps
    if cfg.wall_limit is not None and time.perf_counter() - self.training_started >= cfg.wall_limit:
      self.stop(f"wall_limit={cfg.wall_limit} s reached")
    for rep, stats in done:
      self.latest[rep.seed] = (rep, stats)
      if stats["failed_in_a_row"] >= cfg.max_failed_generations and self.failure is None:
        self.failure = (
          f"seed {rep.seed}: no candidate's episodes ran without failing (non-finite or overflowed physics) in {stats['failed_in_a_row']} generations in a row"
        )
        self.stop(f"stopped: {self.failure}")
      log = self.logs[rep.seed]
      log.write("/generation", stats)
      due = rep.state.generation % cfg.checkpoint_every == 0 or not rep.state.training
      if due:
        log.write("/checkpoint", checkpoint.to_message(rep.state))
        self.checkpointed[rep.seed] = _progress_mark(rep)
      log.flush(sync=due)
    slowest = min((r.state.generation for r in reps if r.state.training), default=None)
    if done and (slowest is None or slowest > self.shown):
      latest = list(self.latest.values())
      number = max(rep.state.generation for rep, _ in done) if slowest is None else slowest  # None: the last ones just ended
      self.messages.say(progress.line(latest, cfg.budget_steps, cfg.max_generations, self.started, number, [self.frac0[rep.seed] for rep, _ in latest]))
      self.shown = np.inf if slowest is None else slowest

  def finish(self) -> list[dict]:
    """Ends the run: the best policies' episodes, the summaries and summary.json — or, stopped by the wall
    limit or a signal, checkpoints and no summary (see _stop_unfinished). Returns the replications' summaries."""
    try:
      return self._finish()
    finally:
      self.messages.close()

  def _finish(self) -> list[dict]:
    out_dir, runner, logs = self.out_dir, self.runner, self.logs
    if self.stop_reason is not None and any(rep.active for rep in runner.reps):
      summaries = _stop_unfinished(runner.reps, logs, self.checkpointed, self.stop_reason, self.messages, out_dir)
      if self.failure is not None:
        failed = f"{self.failure}; checkpointed: see the log's reasons, fix the physics or parameters and continue with resume={out_dir}"
        self.messages.log(f"error: {failed}", error=True)  # the terminal's line is warpevo-train's
        raise TrainingFailed(failed)
      return summaries
    episodes = runner.best_episodes()
    start_ns = time.time_ns()
    trainer = runner.trainers[0]  # what all trainers share: the model, its layout, the episode length
    for rep in runner.reps:
      for ep in episodes.get(rep.seed, []):
        write_episode(logs[rep.seed], trainer.rollout.mjm, trainer.rollout.layout, trainer.cfg.env.max_steps, ep, start_ns)
    summaries = []
    for rep in runner.reps:
      s = rep.summary()
      bp = rep.state.best_post.encoded()
      logs[rep.seed].write("/summary", s | {f"best_post_{k}": bp.get(k) for k in ("theta", "norm_mean", "norm_std")})
      logs[rep.seed].close()
      summaries.append(s)
    summary = {"replications": summaries, "wall_time": time.perf_counter() - self.started, "device": self.info["device_name"]}
    files.write_text(os.path.join(out_dir, "summary.json"), json.dumps(summary, indent=2))
    for s in summaries:
      self.messages.say(
        f"seed {s['seed']}: best {s['best_fitness']}, best post-evaluation {s['best_post_fitness']}, {s['steps']} steps, {s['generations']} generations, {s['wall_time']:.1f} s"
      )
    return summaries


def drive(jobs: list[Job], on_error=None) -> None:
  """Advances every job's trainers in turn until all jobs are done: each trainer's next control steps are
  launched right after its last ones are read (and the generations completed in them logged, each by its
  job), so on a GPU the trainers of all jobs run side by side on their own streams. With ``on_error(job,
  exc)``, a job that raises is dropped (its replications start nothing new) and the others go on — all the
  jobs of a shared trainer that raises; without it the exception propagates. Once warpevo.stop.STOP has
  received a signal, every job stops as at its wall limit."""
  from .trainer import turn

  live = list(jobs)

  def drop(j: Job, e: Exception) -> None:
    if on_error is None:
      raise e
    j.runner.drain()
    on_error(j, e)
    live.remove(j)

  while live:
    if STOP.signum is not None:
      for j in live:
        j.stop(f"{STOP.name} received")
    for t in list({id(t): t for j in live for t in j.runner.trainers}.values()):
      holders = [j for j in live if t in j.runner.trainers]

      def record(out: list, holders: list[Job] = holders) -> None:
        for j in holders:
          mine = [(rep, stats) for rep, stats in out if rep in j.runner.reps]
          try:
            if mine:
              j.record(mine)
          except Exception as e:
            drop(j, e)

      try:
        turn(t, record)
      except Exception as e:  # the trainer's own (its batch): every job it holds
        for j in [j for j in holders if j in live]:
          drop(j, e)
    for j in [j for j in live if not j.running]:
      live.remove(j)


def _progress_mark(rep) -> tuple[int, int]:
  """What a checkpoint of rep holds that can change: its generations and its post-evaluations (the last one
  runs after the last generation)."""
  return rep.state.generation, rep.state.post_evaluations


def _stop_unfinished(reps: list, logs: dict, checkpointed: dict[int, tuple[int, int]], reason: str, messages: RunMessages, out_dir: str) -> list[dict]:
  """The wall limit was reached or a signal came: checkpoint every replication whose state moved since its
  last checkpoint — a generation completed, or a done replication's last post-evaluation, so that a resume
  finds it done (a narrow slot) — close the logs and leave the run unfinished (no summary.json) for
  resume=RUN_DIR. A signal's stop is said also in quiet mode (on stderr) and makes the process exit 128 +
  signal (see main)."""
  for rep in reps:
    if checkpointed[rep.seed] != _progress_mark(rep):
      logs[rep.seed].write("/checkpoint", checkpoint.to_message(rep.state))
    logs[rep.seed].close()
  gens = [rep.state.generation for rep in reps]
  line = f"warpevo: {reason} at generations {min(gens)}–{max(gens)}; continue with resume={out_dir}"
  if STOP.signum is not None:
    STOPPED.append(line)
  messages.say(line, error=STOP.signum is not None)
  return [rep.summary() for rep in reps]
