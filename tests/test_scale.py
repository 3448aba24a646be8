"""Scale-out on the CPU: device pinning per job, the launcher presets compose, a joblib sweep runs its jobs
in parallel processes, submitit's local executor runs a sweep, and a requeued job (auto_resume) continues."""

import json
import os
import signal
import subprocess
import sys
import time

import pytest
from hydra import compose, initialize_config_dir

from warpevo import device
from warpevo.conf import CONF_DIR
from warpevo.config import register
from warpevo.log.reader import read

TINY = ["max_generations=1", "es.pairs=1", "env.max_steps=10", "quiet=true"]


def cli(args, **kw):
  return subprocess.run([sys.executable, "-m", "warpevo", *args], capture_output=True, text=True, timeout=600, **kw)


def test_per_job_device_pinning(monkeypatch):
  monkeypatch.setattr(device.wp, "get_cuda_device_count", lambda: 4)
  assert [device.resolve("per_job", j) for j in range(6)] == ["cuda:0", "cuda:1", "cuda:2", "cuda:3", "cuda:0", "cuda:1"]
  assert device.resolve("auto", 3) == "cuda:0" and device.resolve("cuda:2", 3) == "cuda:2"
  monkeypatch.setattr(device.wp, "get_cuda_device_count", lambda: 0)
  assert device.resolve("per_job", 5) == "cpu"


@pytest.mark.parametrize("launcher,target", [("multi_gpu", "JoblibLauncher"), ("slurm", "SlurmLauncher"), ("submitit_local", "LocalLauncher")])
def test_launcher_presets_compose(launcher, target):
  register()
  with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
    cfg = compose("config", [f"hydra/launcher={launcher}"], return_hydra_config=True)
  assert cfg.hydra.launcher._target_.endswith(target)
  if launcher == "slurm":
    assert cfg.hydra.launcher.gpus_per_node == 1 and cfg.hydra.launcher.tasks_per_node == 1


def test_joblib_sweep_runs_jobs_in_parallel(tmp_path):
  p = cli(["-m", "hydra/launcher=multi_gpu", "device=per_job", "seed=1,2", *TINY, f"hydra.sweep.dir={tmp_path}"])
  assert p.returncode == 0, p.stderr
  assert "Joblib.Parallel(n_jobs=2" in p.stdout + p.stderr
  for job, seed in (("0", 1), ("1", 2)):
    rec = read(str(tmp_path / job / f"seed_{seed}.mcap"))
    assert rec.complete and rec.run["versions"]["device"] == "cpu"


def test_submitit_local_sweep(tmp_path):
  p = cli(["-m", "hydra/launcher=submitit_local", "seed=1,2", *TINY, "device=cpu", f"hydra.sweep.dir={tmp_path}"])
  assert p.returncode == 0, p.stderr
  for job in ("0", "1"):
    assert json.loads((tmp_path / job / "summary.json").read_text())["replications"][0]["generations"] == 1


def test_requeued_job_continues_with_auto_resume(tmp_path):
  args = [
    "auto_resume=true",
    "max_generations=5",
    "es.pairs=1",
    "env.max_steps=10",
    "checkpoint_every=1",
    "device=cpu",
    "quiet=true",
    f"hydra.run.dir={tmp_path / 'run'}",
  ]
  full = cli([*args[:-1], f"hydra.run.dir={tmp_path / 'full'}"])
  assert full.returncode == 0, full.stderr
  proc = subprocess.Popen([sys.executable, "-m", "warpevo", *args], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
  log = tmp_path / "run" / "seed_1.mcap"
  deadline = time.time() + 300
  while time.time() < deadline and not (log.exists() and len(read(str(log)).checkpoints) >= 2):
    time.sleep(0.2)
  os.kill(proc.pid, signal.SIGKILL)  # preempted
  proc.wait()
  again = cli(args)  # the same command, requeued
  assert again.returncode == 0, again.stderr
  a, b = read(str(tmp_path / "full" / "seed_1.mcap")), read(str(log))
  assert [g["generation"] for g in b.generations] == [1, 2, 3, 4, 5]
  assert {k: v for k, v in a.summary.items() if k != "wall_time"} == {k: v for k, v in b.summary.items() if k != "wall_time"}
