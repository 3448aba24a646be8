"""Checkpoint and resume: a run killed with SIGKILL and resumed ends bit-identical to the same run
uninterrupted (CPU); changed configs are refused; the log holds every generation once."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from warpevo import resume
from warpevo.cli import UsageError, check_overrides
from warpevo.job import run
from warpevo.log.arrays import decode
from warpevo.log.reader import read

ARGS = ["replications=2", "max_generations=7", "es.pairs=2", "env.max_steps=25", "checkpoint_every=1", "device=cpu", "quiet=true"]


def final(run_dir):
  out = {}
  for seed in (1, 2):
    rec = read(str(run_dir / f"seed_{seed}.mcap"))
    s = dict(rec.summary)
    s.pop("wall_time")
    out[seed] = (s, [g["generation"] for g in rec.generations], [(g["steps"], g["fitness_best"], g["post_fitness"]) for g in rec.generations])
  return out


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
  d = tmp_path_factory.mktemp("full")
  p = subprocess.run([sys.executable, "-m", "warpevo", *ARGS, f"hydra.run.dir={d}"], capture_output=True, text=True, timeout=600)
  assert p.returncode == 0, p.stderr
  return d


def test_sigkill_and_resume_is_bit_identical(uninterrupted, tmp_path):
  d = tmp_path / "killed"
  proc = subprocess.Popen([sys.executable, "-m", "warpevo", *ARGS, f"hydra.run.dir={d}"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
  kill_at = int(np.random.default_rng().integers(2, 6))
  deadline = time.time() + 300
  while time.time() < deadline:
    time.sleep(0.2)
    logs = [d / f"seed_{s}.mcap" for s in (1, 2)]
    if all(p.exists() for p in logs) and min(len(read(str(p)).generations) for p in logs) >= kill_at:
      break
  os.kill(proc.pid, signal.SIGKILL)
  proc.wait()
  assert not (d / "summary.json").exists()
  records = resume.load(str(d))
  assert min(len(r.checkpoints) for r in records.values()) >= kill_at
  run(resume.resolve(records, [], False), str(d), records)
  a, b = final(uninterrupted), final(d)
  assert a == b
  for seed in (1, 2):
    ta = decode(read(str(uninterrupted / f"seed_{seed}.mcap")).summary["best_post_theta"])
    tb = decode(read(str(d / f"seed_{seed}.mcap")).summary["best_post_theta"])
    np.testing.assert_array_equal(ta, tb)
  assert b[1][1] == list(range(1, 8))  # every generation logged exactly once
  assert json.loads((d / "summary.json").read_text())["replications"][1]["generations"] == 7


def test_wall_limit_stops_cleanly_and_resume_continues_exactly(uninterrupted, tmp_path):
  """wall_limit: no new generation starts once it is reached; the running ones finish, every replication is
  checkpointed, the run is left unfinished. Resumed (twice: once still limited, once without a limit) it ends
  as the uninterrupted run."""
  d = tmp_path / "limited"
  p = subprocess.run(
    [sys.executable, "-m", "warpevo", *ARGS, "wall_limit=1e-9", "quiet=false", f"hydra.run.dir={d}"], capture_output=True, text=True, timeout=600
  )
  assert p.returncode == 0, p.stderr
  assert f"wall_limit=1e-09 s reached at generations 1–1; continue with resume={d}" in p.stdout
  assert not (d / "summary.json").exists()
  records = resume.load(str(d))
  assert [r.checkpoints[-1]["generation"] for r in records.values()] == [1, 1]
  run(resume.resolve(records, [], False), str(d), records)  # the logged limit holds: one more generation
  records = resume.load(str(d))
  assert [len(r.generations) for r in records.values()] == [2, 2] and not (d / "summary.json").exists()
  run(resume.resolve(records, ["wall_limit=null"], False), str(d), records)
  assert final(uninterrupted) == final(d)


def test_an_extended_run_logs_its_new_limit_and_keeps_it_when_resumed_again(uninterrupted, tmp_path):
  """A finished run extended (max_generations 7 → 9) and stopped again after one generation logs the limit it
  now runs to, so inspect and a plain resume=DIR see it: the second resume goes on to 9, not stops at 8."""
  d = tmp_path / "extended"
  d.mkdir()
  for s in (1, 2):
    (d / f"seed_{s}.mcap").write_bytes((uninterrupted / f"seed_{s}.mcap").read_bytes())
  records = resume.load(str(d))
  run(resume.resolve(records, ["max_generations=9", "wall_limit=1e-9"], False), str(d), records)
  records = resume.load(str(d))
  assert [r.config["max_generations"] for r in records.values()] == [9, 9]
  assert [len(r.generations) for r in records.values()] == [8, 8] and not (d / "summary.json").exists()
  run(resume.resolve(records, [], False), str(d), records)
  records = resume.load(str(d))
  assert [[g["generation"] for g in r.generations] for r in records.values()] == [list(range(1, 10))] * 2
  assert (d / "summary.json").exists()


def test_wall_limit_with_streams_stops_every_trainer_and_resumes_in_one(uninterrupted, tmp_path):
  """rollout.streams=2 (the two replications in two trainers): the wall limit drains both; resumed with
  one stream the run ends as the uninterrupted one-stream run."""
  d = tmp_path / "streams"
  p = subprocess.run(
    [sys.executable, "-m", "warpevo", *ARGS, "rollout.streams=2", "wall_limit=1e-9", f"hydra.run.dir={d}"], capture_output=True, text=True, timeout=600
  )
  assert p.returncode == 0, p.stderr
  records = resume.load(str(d))
  assert [r.checkpoints[-1]["generation"] for r in records.values()] == [1, 1] and not (d / "summary.json").exists()
  run(resume.resolve(records, ["wall_limit=null", "rollout.streams=1"], False), str(d), records)
  assert final(uninterrupted) == final(d)


def test_resume_refuses_changes_and_bad_dirs(uninterrupted, tmp_path):
  with pytest.raises(UsageError, match="already finished"):
    check_overrides([f"resume={uninterrupted}"])
  with pytest.raises(UsageError, match="no such directory"):
    check_overrides([f"resume={tmp_path}/nowhere"])
  with pytest.raises(UsageError, match="no seed_.*mcap run logs"):
    check_overrides([f"resume={tmp_path}"])
  d = tmp_path / "copy"
  d.mkdir()
  for s in (1, 2):
    (d / f"seed_{s}.mcap").write_bytes((uninterrupted / f"seed_{s}.mcap").read_bytes())
  with pytest.raises(UsageError, match=r"es.sigma=0.5 differs from the run's es.sigma=0.02"):
    check_overrides([f"resume={d}", "es.sigma=0.5"])
  with pytest.raises(UsageError, match="env= cannot change on resume"):
    check_overrides([f"resume={d}", "env=ant"])
  check_overrides([f"resume={d}", "max_generations=9", "quiet=false"])  # allowed: extends the run
  check_overrides([f"resume={d}", "es.sigma=0.5", "resume_force=true"])
  records = resume.load(str(d))
  for rec in records.values():  # as a run logged before es.lr_decay and es.rank_within existed
    del rec.config["es"]["lr_decay"], rec.config["es"]["rank_within"]
  cfg = resume.resolve(records, ["max_generations=9"], False)
  assert (cfg.es.lr_decay, cfg.es.rank_within, cfg.es.sigma) == (1.0, "all", 0.02)
  with pytest.raises(ValueError, match=r"es.lr_decay=0.5 differs from the run's es.lr_decay=1.0"):
    resume.resolve(records, ["max_generations=9", "es.lr_decay=0.5"], False)
  (d / "seed_1.mcap").write_bytes(b"junk")
  with pytest.raises(UsageError, match="not a readable warpevo log"):
    check_overrides([f"resume={d}"])


def test_multirun_resume_together_continues_each_dir_exactly(uninterrupted, tmp_path):
  """``-m resume=DIR,… together=true`` continues every listed run in place, side by side."""
  d = tmp_path / "limited"
  p = subprocess.run([sys.executable, "-m", "warpevo", *ARGS, "wall_limit=1e-9", f"hydra.run.dir={d}"], capture_output=True, text=True, timeout=600)
  assert p.returncode == 0, p.stderr
  p = subprocess.run(
    [sys.executable, "-m", "warpevo", "-m", f"resume={d}", "together=true", "wall_limit=null", f"hydra.sweep.dir={tmp_path / 'sweep'}"],
    capture_output=True,
    text=True,
    timeout=600,
  )
  assert p.returncode == 0, p.stderr
  assert final(d) == final(uninterrupted)
  assert not list((tmp_path / "sweep").glob("*/.hydra"))


def _signalled(args: list[str], logs: list, sig: int) -> subprocess.Popen:
  """Starts warpevo-train with args and sends sig once every log in logs holds two generations."""
  proc = subprocess.Popen([sys.executable, "-m", "warpevo", *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
  deadline = time.time() + 300
  while time.time() < deadline and proc.poll() is None:
    time.sleep(0.1)
    if all(p.exists() for p in logs) and min(len(read(str(p)).generations) for p in logs) >= 2:
      break
  os.kill(proc.pid, sig)
  proc.wait(timeout=120)
  return proc


# A run that would last ~1000 generations: a signal cannot miss it.
LONG = [a for a in ARGS if not a.startswith(("max_generations", "checkpoint_every"))] + ["max_generations=1000", "checkpoint_every=1000"]


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT], ids=["SIGTERM", "SIGINT"])
def test_signal_stops_cleanly_and_resume_continues(uninterrupted, tmp_path, sig):
  """SIGTERM or SIGINT (preemption, Ctrl-C): the running generations finish, every replication is
  checkpointed at its last logged generation (the only checkpoint: checkpoint_every is 1000), the run is left
  unfinished and the process exits 128 + signal; the generations so far are the uninterrupted run's, and a
  resume continues from there."""
  d = tmp_path / "signalled"
  proc = _signalled([*LONG, f"hydra.run.dir={d}"], [d / f"seed_{s}.mcap" for s in (1, 2)], sig)
  out, err = proc.communicate()
  assert proc.returncode == 128 + sig, err
  name = signal.Signals(sig).name
  records = resume.load(str(d))
  last = [r.generations[-1]["generation"] for r in records.values()]
  assert f"warpevo: {name} received at generations {min(last)}–{max(last)}; continue with resume={d}" in err
  assert not (d / "summary.json").exists() and "Traceback" not in err
  for r in records.values():
    assert [c["generation"] for c in r.checkpoints] == [r.generations[-1]["generation"]]
  ref = final(uninterrupted)
  got = {seed: [(g["steps"], g["fitness_best"], g["post_fitness"]) for g in r.generations] for seed, r in records.items()}
  n = min(min(last), 7)
  assert all(got[s][:n] == ref[s][2][:n] for s in (1, 2))
  run(resume.resolve(records, [f"max_generations={max(last) + 1}"], False), str(d), records)
  assert [[g["generation"] for g in read(str(d / f"seed_{s}.mcap")).generations] for s in (1, 2)] == [list(range(1, max(last) + 2))] * 2


def test_signal_stops_a_sweep_and_starts_no_further_job(tmp_path):
  """SIGTERM during a sweep's first job: that job stops cleanly and is resumable, the next is not started
  (its dir holds no log), the sweep exits 143."""
  sweep = tmp_path / "sweep"
  proc = _signalled(["-m", *LONG, "seed=1,3", f"hydra.sweep.dir={sweep}"], [sweep / "0" / f"seed_{s}.mcap" for s in (1, 2)], signal.SIGTERM)
  out, err = proc.communicate()
  assert proc.returncode == 143, err
  assert "job 1 (" in err and "not started: SIGTERM received" in err
  assert not list((sweep / "1").glob("seed_*.mcap")) and not (sweep / "0" / "summary.json").exists()
  assert all(r.checkpoints for r in resume.load(str(sweep / "0")).values())


def test_a_stop_after_a_replication_is_done_resumes_it_done(tmp_path):
  """Replications reaching the step budget at different generations: stopped (as by a wall limit) after one
  has finished and run its last post-evaluation, the run checkpoints that too, so the resume finds it done —
  a narrow slot, nothing re-run — and ends as the run uninterrupted."""
  from hydra import compose, initialize_config_dir
  from omegaconf import OmegaConf

  from warpevo.conf import CONF_DIR
  from warpevo.config import register
  from warpevo.job import Job, drive

  register()
  args = ["replications=3", "es.pairs=2", "env.max_steps=25", "budget_steps=3000", "checkpoint_every=100", "device=cpu", "quiet=true"]
  with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
    cfg = OmegaConf.to_object(compose("config", args))
  run(cfg, str(tmp_path / "full"))
  j = Job(cfg, str(tmp_path / "cut"))
  j.ready()
  reps = j.runner.reps
  while not any(not r.active for r in reps):  # until one is done, its last post-evaluation included
    j.runner.turn(j.record)
  assert any(r.active for r in reps), "all ended together: pick another budget"
  done = [r.seed for r in reps if not r.active]
  j.stop("test stop")
  drive([j])
  assert j.finish() and not (tmp_path / "cut" / "summary.json").exists()
  records = resume.load(str(tmp_path / "cut"))
  resumed = Job(resume.resolve(records, [], False), str(tmp_path / "cut"), records)
  resumed.ready()
  t = resumed.runner.trainers[0]
  assert [r.seed for r in t.reps if not r.active] == done
  assert [s.hi - s.lo for s, r in zip(t.slots, t.reps) if r.seed in done] == [2] * len(done)
  drive([resumed])
  resumed.finish()
  want, got = (json.loads((tmp_path / d / "summary.json").read_text())["replications"] for d in ("full", "cut"))
  for a, b in zip(want, got):
    a.pop("wall_time"), b.pop("wall_time")
  assert want == got


def _train(monkeypatch, *args):
  """warpevo-train in this process; its exit code (0 when it returns)."""
  from warpevo.tools import train

  monkeypatch.setattr(sys, "argv", ["warpevo-train", *args])
  try:
    train.main()
  except SystemExit as e:
    return e.code
  return 0


def _errors(err):
  return [ln for ln in err.splitlines() if ln.strip() and "CUDA" not in ln]


def test_a_full_disk_stops_with_one_line_and_resume_ends_identical(uninterrupted, tmp_path, monkeypatch, capsys):
  """ENOSPC at a checkpoint's fsync: one line naming the file and how to go on, exit 1; resumed once the
  disk has room, the run ends as the uninterrupted one."""
  import errno

  from warpevo.log.writer import RunLog

  d = tmp_path / "full"
  real, synced = RunLog.flush, []

  def flush(self, sync=False):
    if sync:
      synced.append(self.path)
      if len(synced) == 5:  # generation 3's checkpoint of the first replication
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), self.path)
    real(self, sync)

  with monkeypatch.context() as m:
    m.setattr(RunLog, "flush", flush)
    assert _train(m, *ARGS, f"hydra.run.dir={d}") == 1
  line = f"warpevo-train: error: No space left on device ({synced[-1]}); its checkpoints are kept: continue with resume={d}"
  assert _errors(capsys.readouterr().err) == [line]
  assert min(r.checkpoints[-1]["generation"] for r in resume.load(str(d)).values()) == 2 and not (d / "summary.json").exists()
  assert _train(monkeypatch, f"resume={d}") == 0
  assert final(uninterrupted) == final(d)


def test_a_read_only_dir_on_resume_changes_nothing_and_stays_resumable(uninterrupted, tmp_path, monkeypatch, capsys):
  """EROFS on the first log resume writes: one line, exit 1, the logs as they were (no temporary file
  left); resumed once writable, the run ends as the uninterrupted one."""
  import errno

  from warpevo.log import writer

  d = tmp_path / "ro"
  assert _train(monkeypatch, *ARGS, "wall_limit=1e-9", f"hydra.run.dir={d}") == 0
  before = {p.name: p.read_bytes() for p in sorted(d.iterdir()) if p.is_file() and not p.name.endswith(".log")}
  real = writer.RunLog.__init__

  def read_only(self, path):
    raise OSError(errno.EROFS, os.strerror(errno.EROFS), path)

  with monkeypatch.context() as m:
    m.setattr(writer.RunLog, "__init__", read_only)
    assert _train(m, f"resume={d}", "wall_limit=null") == 1
  err = _errors(capsys.readouterr().err)
  assert err == [f"warpevo-train: error: Read-only file system ({d / 'seed_1.mcap.resume'}); its checkpoints are kept: continue with resume={d}"]
  assert {p.name: p.read_bytes() for p in sorted(d.iterdir()) if p.is_file() and not p.name.endswith(".log")} == before
  assert writer.RunLog.__init__ is real
  assert _train(monkeypatch, f"resume={d}", "wall_limit=null") == 0
  assert final(uninterrupted) == final(d)


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGUSR2], ids=["SIGTERM", "SIGUSR2"])
def test_a_signal_stops_a_submitit_job_cleanly_and_resume_continues(uninterrupted, tmp_path, sig):
  """A sweep job that submitit runs in a process of its own (hydra/launcher=submitit_local), sent SIGTERM
  (preemption) or SIGUSR2 (submitit's and SLURM's warning before a time limit): its running generations
  finish, every replication is checkpointed at its last logged generation, the job ends, the sweep names it
  stopped (exit 1), and a resume continues it with nothing lost."""
  sweep = tmp_path / "sweep"
  logs = [sweep / "0" / f"seed_{s}.mcap" for s in (1, 2)]
  proc = subprocess.Popen(
    [sys.executable, "-m", "warpevo", "-m", "hydra/launcher=submitit_local", *LONG, f"hydra.sweep.dir={sweep}"],
    stdout=subprocess.PIPE,
    stderr=subprocess.PIPE,
    text=True,
  )
  deadline = time.time() + 300
  while time.time() < deadline and proc.poll() is None:
    time.sleep(0.1)
    if all(p.exists() for p in logs) and min(len(read(str(p)).generations) for p in logs) >= 2:
      break
  (job,) = [p for p in (sweep / ".submitit").iterdir() if p.name.isdigit()]  # the job's id: its controller's process id
  (task,) = Path(f"/proc/{job.name}/task/{job.name}/children").read_text().split()  # the process that runs the job
  os.kill(int(task), sig)
  out, err = proc.communicate(timeout=300)
  records = resume.load(str(sweep / "0"))
  last = [r.generations[-1]["generation"] for r in records.values()]
  line = f"job 0 ({sweep / '0'}): warpevo: {signal.Signals(sig).name} received at generations {min(last)}–{max(last)}; continue with resume={sweep / '0'}"
  assert proc.returncode == 1 and line in err.splitlines()[-1], err
  assert not (sweep / "0" / "summary.json").exists() and "Traceback" not in err
  for r in records.values():
    assert [c["generation"] for c in r.checkpoints] == [r.generations[-1]["generation"]]
  ref = final(uninterrupted)
  n = min(min(last), 7)
  assert all([(g["steps"], g["fitness_best"], g["post_fitness"]) for g in records[s].generations][:n] == ref[s][2][:n] for s in (1, 2))
  run(resume.resolve(records, [f"max_generations={max(last) + 1}"], False), str(sweep / "0"), records)
  assert [[g["generation"] for g in read(str(p)).generations] for p in logs] == [list(range(1, max(last) + 2))] * 2
