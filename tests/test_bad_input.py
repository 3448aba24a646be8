"""Every row of tools/bad_inputs.py (docs/bad-input.md): the exact one-line error, exit code 2."""

import subprocess
import sys

import pytest

from tools.bad_inputs import CASES
from warpevo import rundir
from warpevo.cli import check_overrides
from warpevo.job import run
from warpevo.log.reader import read
from warpevo.log.writer import RunLog
from warpevo.tools import carry, export, inspect_run, replay, report

TOOLS = {
  "warpevo-inspect": inspect_run.main,
  "warpevo-report": report.main,
  "warpevo-replay": replay.main,
  "warpevo-carry": carry.main,
  "warpevo-export": export.main,
}


@pytest.fixture(scope="module")
def scratch(tmp_path_factory):
  d = tmp_path_factory.mktemp("bad")
  from hydra import compose, initialize_config_dir
  from omegaconf import OmegaConf

  from warpevo.conf import CONF_DIR
  from warpevo.config import register

  register()
  with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
    cfg = OmegaConf.to_object(compose("config", ["max_generations=1", "es.pairs=1", "env.max_steps=10", "device=cpu", "quiet=true"]))
  run(cfg, str(d / "finished"))
  (d / "corrupt").mkdir()
  (d / "corrupt" / "seed_1.mcap").write_bytes(b"garbage\x00" * 8)
  (d / "junk.mcap").write_bytes(b"not an mcap")
  (d / "cut.mcap").write_bytes((d / "finished" / "seed_1.mcap").read_bytes()[:20])
  (d / "empty").mkdir()
  (d / "untrained").mkdir()
  log = RunLog(str(d / "untrained" / "seed_1.mcap"))  # as a run killed before its first checkpoint leaves it
  log.write("/run", read(str(d / "finished" / "seed_1.mcap")).run)
  log.close()
  return d


@pytest.mark.parametrize("prog,args,message", CASES, ids=[" ".join(c[1]) for c in CASES])
def test_bad_input(prog, args, message, scratch, capsys):
  args = [a.replace("{dir}", str(scratch)) for a in args]
  message = message.replace("{dir}", str(scratch))
  if prog == "warpevo-train":  # as warpevo-train's main checks, before Hydra creates or writes a directory
    with pytest.raises(ValueError) as e:
      cfg = check_overrides(args)
      rundir.guard(args, cfg.resume, cfg.auto_resume)
    assert str(e.value) == message
  else:
    assert TOOLS[prog](args) == 2
    assert capsys.readouterr().err.strip() == f"{prog}: error: {message}"


def test_at_least_seventy_cases():
  assert len(CASES) >= 70


def test_train_exit_code_and_stderr(tmp_path):
  p = subprocess.run([sys.executable, "-m", "warpevo", "es.sigma=0"], cwd=tmp_path, capture_output=True, text=True, timeout=300)
  err = [ln for ln in p.stderr.splitlines() if ln.strip() and "CUDA" not in ln]
  assert p.returncode == 2 and err == ["warpevo-train: error: es.sigma=0.0 must be > 0"]
  assert not (tmp_path / "runs").exists()


def test_multirun_keeps_other_jobs_when_one_fails(tmp_path, monkeypatch, capsys):
  """Every value is checked before a sweep starts, so a job fails only while it trains: job 1 made to fail
  there costs job 0 nothing, its error is in its dir and the exit code is 1."""
  from warpevo.tools import train

  real = train.run

  def run(cfg, out_dir, records=None, job=0, log_name="train"):
    if job == 1:
      raise RuntimeError("injected failure")
    return real(cfg, out_dir, records, job, log_name)

  monkeypatch.setattr(train, "run", run)
  monkeypatch.setattr(train, "FAILED_JOBS", [])
  args = ["-m", "seed=1,2", "max_generations=1", "es.pairs=1", "env.max_steps=10", "device=cpu", "quiet=true", f"hydra.sweep.dir={tmp_path}"]
  monkeypatch.setattr(sys, "argv", ["warpevo-train", *args])
  with pytest.raises(SystemExit) as e:
    train.main()
  assert e.value.code == 1
  err = capsys.readouterr().err
  assert (tmp_path / "0" / "summary.json").exists() and not (tmp_path / "1" / "summary.json").exists()
  assert (tmp_path / "1" / "error.txt").read_text() == "RuntimeError: injected failure\n"
  assert "1 job(s) failed" in err and f"job 1 ({tmp_path / '1'}): RuntimeError: injected failure" in err
