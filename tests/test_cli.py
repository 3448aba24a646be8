"""warpevo-train end to end: every group choice composes and trains, presets compose, multirun writes one
dir per job (bad input: tests/test_bad_input.py)."""

import json
import os
import subprocess
import sys

import pytest
from hydra import compose, initialize_config_dir
from mcap.reader import NonSeekingReader
from omegaconf import OmegaConf

from tools.benchmarks.ttf import ttf_config
from warpevo.conf import CONF_DIR
from warpevo.config import register
from warpevo.envs import robot_of
from warpevo.job import run
from warpevo.log.reader import read

TINY = ["max_generations=2", "es.pairs=2", "env.max_steps=20", "device=cpu", "quiet=true"]


def config(overrides):
  register()
  with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
    return OmegaConf.to_object(compose("config", overrides))


def cli(args, cwd):
  env = dict(os.environ, PYTHONUNBUFFERED="1")
  return subprocess.run([sys.executable, "-m", "warpevo", *args], cwd=cwd, capture_output=True, text=True, env=env, timeout=600)


@pytest.mark.parametrize("env", ["hopper", "ant"])
@pytest.mark.parametrize("network", ["standard", "gated"])
@pytest.mark.parametrize("strategy", ["paired", "per_behaviour"])
def test_every_condition_trains(env, network, strategy, tmp_path):
  cfg = config([f"env={env}", f"network={network}", f"strategy={strategy}", *TINY])
  assert cfg.network.hidden == {"hopper": 50, "ant": 100}[env]
  summaries = run(cfg, str(tmp_path))
  assert len(summaries) == 1 and summaries[0]["generations"] == 2 and summaries[0]["steps"] > 0
  written = json.loads((tmp_path / "summary.json").read_text())
  assert written["replications"][0]["seed"] == 1
  assert not (tmp_path / "summary.json.tmp").exists()
  with open(tmp_path / "seed_1.mcap", "rb") as f:
    topics = [ch.topic for _, ch, _ in NonSeekingReader(f).iter_messages(log_time_order=False)]  # file order
  assert topics.count("/generation") == 2 and topics[0] == "/run" and topics[-1] == "/summary"


def test_presets_compose():
  q = config(["experiment=quickstart"])
  assert (q.env.name, q.es.pairs, q.max_generations) == ("hopper", 8, 10)
  p = config(["experiment=paper_ant"])
  assert (p.env.name, p.network.hidden, p.budget_steps, p.es.pairs, p.es.sigma) == ("ant", 100, 100_000_000, 20, 0.02)
  big = config(["experiment=large_population"])
  assert (big.env.name, big.es.pairs, big.es.lr, big.es.sigma, big.strategy.name, big.budget_steps) == ("hopper", 512, 0.1, 0.1, "per_behaviour", 50_000_000)
  h = config(["experiment=paper_hopper", "network=gated", "es.sigma=0.03"])
  assert (h.network.type, h.es.sigma, h.strategy.name, h.budget_steps) == ("gated", 0.03, "paired", 50_000_000)
  # The study's settings, each from its one home: config.py's defaults (Hopper) or the robot's env file (Ant).
  study = {"hopper": (50, 50_000_000), "ant": (100, 100_000_000)}
  for robot, (hidden, budget) in study.items():
    for c in (config([f"experiment=paper_{robot}", "network=gated"]), config([f"env={robot}", "strategy=per_behaviour"])):
      got = (c.env.name, c.network.hidden, c.budget_steps, c.network.split, c.strategy.post_episodes, c.es.pairs, c.es.sigma, c.es.lr)
      assert got == (robot, hidden, budget, "paper", 4, 20, 0.02, 0.01)


def test_large_population_trains_what_the_ttf_case_measured():
  """BENCHMARKS.md's time to fitness times `tools/bench.py --case ttf --strategy per_behaviour --pairs 512 --lr
  0.1 --sigma 0.1`; the preset must train exactly that setting, but for its step budget (the ttf case stops on
  the clock)."""
  preset = config(["experiment=large_population", "device=cpu"])
  timed = ttf_config("hopper", {"strategy": "per_behaviour", "pairs": 512, "lr": 0.1, "sigma": 0.1}, "cpu")
  # Built in code, the ttf config names no robot: it trains the package's robot of its env's name.
  timed.budget_steps, timed.env.robot = preset.budget_steps, robot_of(timed.env)
  assert timed == preset


def test_multirun_writes_every_job(tmp_path):
  p = cli(["-m", "strategy=paired,per_behaviour", *TINY, "max_generations=1", f"hydra.sweep.dir={tmp_path}/sweep"], tmp_path)
  assert p.returncode == 0, p.stderr
  for job in ("0", "1"):
    summary = json.loads((tmp_path / "sweep" / job / "summary.json").read_text())
    assert summary["replications"][0]["generations"] == 1
  assert not (tmp_path / "runs").exists()


def test_together_runs_the_jobs_side_by_side_with_the_same_results(tmp_path):
  """together=true: the sweep's jobs train in one process — here all four in one shared batch, each with its
  own strategy and network type and the same seed; each job's results (best episodes included) equal those
  of the same sweep run job after job, and its progress lines carry its number."""
  sweep = ["-m", "network=standard,gated", "strategy=paired,per_behaviour", *TINY]
  a = cli([*sweep, "together=true", "quiet=false", f"hydra.sweep.dir={tmp_path / 'together'}"], tmp_path)
  b = cli([*sweep, f"hydra.sweep.dir={tmp_path / 'apart'}"], tmp_path)
  assert a.returncode == 0 and b.returncode == 0, a.stderr + b.stderr
  for job in range(4):
    sa, sb = (json.loads((tmp_path / d / str(job) / "summary.json").read_text())["replications"] for d in ("together", "apart"))
    for s in sa + sb:
      s.pop("wall_time")
    assert sa == sb
    ra, rb = ([(m["behaviour"], m["return"]) for m in read(str(tmp_path / d / str(job) / "seed_1.mcap")).rollouts] for d in ("together", "apart"))
    assert ra == rb and len(ra) == 2
  lines = a.stdout.splitlines()
  assert sum("worlds shared by 4 runs" in line for line in lines) == 4
  assert any(line.startswith("[job 3] gen ") for line in lines)
  first_done = next(i for i, line in enumerate(lines) if "seed 1: best" in line)
  assert any(line.startswith("[job 3] gen ") for line in lines[:first_done])  # job 3 trained before job 0 finished


def test_together_needs_the_basic_launcher(tmp_path):
  p = cli(["-m", "seed=1,2", *TINY, "together=true", "hydra/launcher=multi_gpu", f"hydra.sweep.dir={tmp_path}"], tmp_path)
  assert "together=true runs the jobs in this process: it needs Hydra's basic launcher" in p.stderr
  assert p.returncode != 0
  assert not list(tmp_path.glob("*/summary.json"))


def test_progress_prints_one_line_per_generation_of_the_slowest_replication(tmp_path, capsys):
  """Replications keep their own pace, yet the progress shows one line per generation (when the slowest
  replication still training completes one), numbered 1, 2, 3."""
  cfg = config(["replications=3", "max_generations=3", "es.pairs=2", "env.max_steps=80", "rollout.check_every=10", "device=cpu"])
  run(cfg, str(tmp_path))
  lines = [line for line in capsys.readouterr().out.splitlines() if line.startswith("gen ")]
  assert [int(line.split("|")[0].split()[1]) for line in lines] == [1, 2, 3], lines
  assert all("s/gen" in line and "ETA" in line for line in lines)


def test_progress_is_numbered_by_the_slowest_replication_when_paces_differ(tmp_path, capsys):
  """Under a step budget replications run different numbers of generations (their episodes differ in
  length); each line is numbered by the slowest replication still training — rising, never repeated (it
  skips ahead when the slowest finishes) — and the last by the replication that finished last."""
  cfg = config(["replications=3", "budget_steps=6000", "es.pairs=2", "env.max_steps=80", "rollout.check_every=10", "device=cpu"])
  summaries = run(cfg, str(tmp_path))
  generations = sorted(s["generations"] for s in summaries)
  assert generations[0] < generations[-1], generations  # the paces differ, or this tests nothing
  numbers = [int(line.split("|")[0].split()[1]) for line in capsys.readouterr().out.splitlines() if line.startswith("gen ")]
  # Until the replication with the fewest generations (g0) ends, it or a slower one is the slowest: 1 … g0 − 1 in a row.
  assert numbers[: generations[0] - 1] == list(range(1, generations[0])), (numbers, generations)
  assert all(a < b for a, b in zip(numbers, numbers[1:])) and numbers[-1] in generations, (numbers, generations)


def test_progress_eta_counts_only_this_process_pace():
  """A resumed run's ETA comes from the progress made since it resumed, not from steps logged before."""
  import time

  from warpevo import progress

  stats = {"steps": 600, "best_post_fitness": 1.0, "best_fitness": 2.0, "generation": 7, "failed": 0, "ls_limit": 0, "reasons": {}, "wall": {"generation": 0.5}}
  line = progress.line([(None, stats)], 1000, None, time.perf_counter() - 10.0, 7, frac0=[0.5])
  eta = float(line.rsplit("ETA", 1)[1].split()[0])
  assert 39 <= eta <= 41, line  # 10 s for 10% of the budget, 40% left
  fresh = float(progress.line([(None, stats)], 1000, None, time.perf_counter() - 10.0, 7).rsplit("ETA", 1)[1].split()[0])
  assert 6 <= fresh <= 7.5  # 10 s for 60%: 6.7 s left


def test_progress_eta_is_the_slowest_replications():
  """Replications at their own pace: the run ends when the last one does. Both resumed at 50%, one now at
  60% (40 s to go at 10% per 10 s), one at 90% (2.5 s): ETA 40 s, not the 10 s of their mean."""
  import time

  from warpevo import progress

  common = {"best_post_fitness": 1.0, "best_fitness": 2.0, "generation": 7, "failed": 0, "ls_limit": 0, "reasons": {}, "wall": {"generation": 0.5}}
  gen_stats = [(None, common | {"steps": 600}), (None, common | {"steps": 900})]
  line = progress.line(gen_stats, 1000, None, time.perf_counter() - 10.0, 7, frac0=[0.5, 0.5])
  assert 39 <= float(line.rsplit("ETA", 1)[1].split()[0]) <= 41, line
  done = [(None, common | {"steps": 1000}), (None, common | {"steps": 1200})]
  assert progress.line(done, 1000, None, time.perf_counter() - 10.0, 7, frac0=[0.5, 0.5]).rsplit("ETA", 1)[1].split()[0] == "0"


def test_together_notes_a_failed_job_and_finishes_the_others(tmp_path, monkeypatch, capsys):
  """A together job that raises while training (its trainer, or logging its generations), while being
  built or readied, or while finishing, gets its error.txt and a FAILED_JOBS line and starts nothing new;
  the other jobs train on and finish, and a job that failed before finishing is not finished. Every job is
  built (restored) before any is readied: a shared batch is built knowing every run's done replications."""
  from warpevo import trainer
  from warpevo.tools import train

  class FakeTrainer:
    def __init__(self, job):
      self.job, self.turns, self.drained = job, 0, False

    def end(self):
      self.turns += 1
      if self.job.number == 0 and self.turns == 2:
        raise RuntimeError("job 0 broke")
      return [(self.job.rep, {})]

    def begin(self):
      pass

  class FakeRunner:
    def __init__(self, number):
      self.number, self.rep = number, object()
      self.trainers, self.reps = [FakeTrainer(self)], [self.rep]

    def drain(self):
      self.trainers[0].drained = True

  class FakeJob:
    def __init__(self, cfg, out_dir, records, job, label, runner, log_name):
      if job == 3:
        raise ValueError("cannot build")
      self.job, self.runner, self.finished = job, runner, False
      built.append(self)
      events.append(("built", job))

    def ready(self):
      events.append(("ready", self.job))
      if self.job == 5:
        raise MemoryError("no room for the batch")

    def record(self, done):
      assert done == [(self.runner.rep, {})]
      if self.job == 4:
        raise OSError("disk full")

    @property
    def running(self):
      return self.runner.trainers[0].turns < 3

    def finish(self):
      if self.job == 2:
        raise ValueError("cannot finish")
      self.finished = True

  runners, built, events = [FakeRunner(n) for n in range(6)], [], []
  monkeypatch.setattr(trainer.Runner, "together", staticmethod(lambda runs: runners))
  monkeypatch.setattr(train, "Job", FakeJob)
  monkeypatch.setattr(train, "FAILED_JOBS", [])
  for n in range(6):
    (tmp_path / str(n)).mkdir()
  monkeypatch.setattr(
    train, "TOGETHER", [(None, "cpu", str(tmp_path / str(n)), None, n, tmp_path / str(n) / "error.txt", f"seed={n}", "train") for n in range(6)]
  )
  train._run_together()
  errors = {
    0: "RuntimeError: job 0 broke",
    2: "ValueError: cannot finish",
    3: "ValueError: cannot build",
    4: "OSError: disk full",
    5: "MemoryError: no room for the batch",
  }
  assert [r.trainers[0].turns for r in runners] == [2, 3, 3, 0, 1, 0]
  assert [r.trainers[0].drained for r in runners] == [True, False, False, True, True, True]
  assert [(j.job, j.finished) for j in built] == [(0, False), (1, True), (2, False), (4, False), (5, False)]
  assert events == [("built", n) for n in (0, 1, 2, 4, 5)] + [("ready", n) for n in (0, 1, 2, 4, 5)]
  for n in range(6):
    f = tmp_path / str(n) / "error.txt"
    assert (f.read_text() if f.exists() else None) == (errors[n] + "\n" if n in errors else None)
  assert train.FAILED_JOBS == [f"job {n} ({tmp_path / str(n)}): {errors[n]}" for n in (3, 5, 4, 0, 2)]
  assert "warpevo-train: job 0 (seed=0) failed: RuntimeError: job 0 broke" in capsys.readouterr().err
  assert train.TOGETHER == []


def test_messages_and_progress_also_go_to_the_run_dirs_log_file(tmp_path, monkeypatch, capsys):
  """The run dir's job log (``<hydra.job.name>.log``) gets every line the terminal gets, time-stamped, through
  Python's logging; quiet=true silences the terminal, not the log; a stop's line is logged too."""
  import re

  from warpevo.tools import train

  args = ["replications=2", "max_generations=3", "es.pairs=1", "env.max_steps=10", "device=cpu"]

  def logged(path):
    stamp = r"\[\d{4}-\d\d-\d\d \d\d:\d\d:\d\d,\d{3}\]\[INFO\] - (.*)"
    return [re.fullmatch(stamp, ln).group(1) for ln in path.read_text().splitlines()]

  monkeypatch.setattr(sys, "argv", ["warpevo-train", *args, "quiet=false", f"hydra.run.dir={tmp_path / 'a'}"])
  train.main()
  out = capsys.readouterr().out.splitlines()
  assert out[0].startswith("warpevo: hopper standard paired × 2 on ") and [ln.split("|")[0].split() for ln in out[1:4]] == [
    ["gen", "1"],
    ["gen", "2"],
    ["gen", "3"],
  ]
  assert out[4].startswith("seed 1: best ") and out[5].startswith("seed 2: best ") and len(out) == 6
  assert logged(tmp_path / "a" / "train.log") == out
  monkeypatch.setattr(sys, "argv", ["warpevo-train", *args, "quiet=true", "hydra.job.name=mine", f"hydra.run.dir={tmp_path / 'b'}"])
  train.main()
  assert capsys.readouterr().out == ""
  quiet = logged(tmp_path / "b" / "mine.log")
  assert [ln.split()[:2] for ln in quiet] == [ln.split()[:2] for ln in out] and not (tmp_path / "b" / "train.log").exists()
  monkeypatch.setattr(sys, "argv", ["warpevo-train", *args, "quiet=true", "wall_limit=1e-9", f"hydra.run.dir={tmp_path / 'c'}"])
  train.main()
  assert logged(tmp_path / "c" / "train.log")[-1] == f"warpevo: wall_limit=1e-09 s reached at generations 1–1; continue with resume={tmp_path / 'c'}"
