"""The built wheel is what users install: without ``-e``, in a fresh virtual environment, it holds every
config group (the launcher presets included) and runs a one-job sweep through ``hydra/launcher=multi_gpu``."""

import json
import os
import shutil
import subprocess
import sys
import venv
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_the_wheel_runs_a_sweep_through_a_launcher_preset(tmp_path):
  src, wheels = tmp_path / "src", tmp_path / "wheels"
  # A copy of the sources: a build/ left in the checkout by an earlier build would be packed again.
  shutil.copytree(ROOT, src, ignore=shutil.ignore_patterns(".*", "build", "*.egg-info", "__pycache__", "runs", "study", "docs"))
  build = subprocess.run([sys.executable, "-m", "pip", "wheel", str(src), "--no-deps", "-q", "-w", str(wheels)], capture_output=True, text=True, timeout=600)
  assert build.returncode == 0, build.stdout + build.stderr
  (wheel,) = wheels.glob("warpevo-*.whl")
  env_dir = tmp_path / "venv"
  venv.create(env_dir, system_site_packages=True, with_pip=True)  # the dependencies from this environment
  py = env_dir / "bin" / "python"
  install = subprocess.run([str(py), "-m", "pip", "install", "--no-deps", "--no-index", "-q", str(wheel)], capture_output=True, text=True, timeout=600)
  assert install.returncode == 0, install.stdout + install.stderr
  where = subprocess.run(
    [str(py), "-c", "import warpevo.conf, os; print(os.path.dirname(warpevo.conf.__file__))"], capture_output=True, text=True, cwd=tmp_path
  )
  conf = Path(where.stdout.strip())
  assert conf.is_relative_to(env_dir), f"warpevo imported from {conf}, not the wheel"
  assert sorted(p.name for p in (conf / "hydra" / "launcher").glob("*.yaml")) == ["multi_gpu.yaml", "slurm.yaml"]
  sweep = tmp_path / "sweep"
  args = ["-m", "hydra/launcher=multi_gpu", "hydra.launcher.n_jobs=1", "seed=5", "max_generations=1", "es.pairs=1", "env.max_steps=10"]
  p = subprocess.run(
    [str(env_dir / "bin" / "warpevo-train"), *args, "device=cpu", "quiet=true", f"hydra.sweep.dir={sweep}"],
    capture_output=True,
    text=True,
    cwd=tmp_path,
    env=os.environ | {"PYTHONPATH": ""},
    timeout=600,
  )
  assert p.returncode == 0, p.stdout + p.stderr
  summary = json.loads((sweep / "0" / "summary.json").read_text())
  assert [r["seed"] for r in summary["replications"]] == [5]
  assert "hydra/launcher: multi_gpu" in (sweep / "0" / ".hydra" / "hydra.yaml").read_text()
