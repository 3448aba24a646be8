"""A directory that holds a run is written only by that run: a fresh run there is refused before anything
is written, auto_resume on a finished run does nothing, and a run stopped before its first checkpoint
starts again (auto_resume) or is named as untrained (resume=)."""

import os
import subprocess
import sys

import pytest

from warpevo import rundir
from warpevo.log.reader import read
from warpevo.log.writer import RunLog, continue_log

ARGS = ["replications=2", "max_generations=5", "es.pairs=2", "env.max_steps=25", "checkpoint_every=1", "device=cpu", "quiet=true"]


def cli(args):
  return subprocess.run([sys.executable, "-m", "warpevo", *args], capture_output=True, text=True, timeout=600)


def errors(p):
  """stderr's lines, less Warp's note that a CPU-only machine has no CUDA driver."""
  return [ln for ln in p.stderr.splitlines() if ln.strip() and "CUDA" not in ln]


def snapshot(d):
  """Every file under d with its bytes and modification time."""
  out = {}
  for root, _, files in os.walk(d):
    for f in files:
      p = os.path.join(root, f)
      out[p] = (open(p, "rb").read(), os.stat(p).st_mtime_ns)
  return out


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
  d = tmp_path_factory.mktemp("sweep") / "0"  # job 0 of a sweep dir, to be named either way
  p = cli([*ARGS, f"hydra.run.dir={d}"])
  assert p.returncode == 0, p.stderr
  return d


def only_run_message(src, dst):
  """A log as a run leaves it when killed before its first checkpoint: its /run message alone."""
  log = RunLog(str(dst))
  log.write("/run", read(str(src)).run)
  log.close()


def test_holds(finished, tmp_path):
  assert rundir.holds(finished) == rundir.FINISHED
  assert rundir.holds(tmp_path) == rundir.NOTHING
  for s in (1, 2):
    only_run_message(finished / f"seed_{s}.mcap", tmp_path / f"seed_{s}.mcap")
  assert rundir.holds(tmp_path) == rundir.UNTRAINED
  rec = read(str(finished / "seed_1.mcap"))
  continue_log(str(tmp_path / "seed_1.mcap"), rec.messages, 2).close()
  assert rundir.holds(tmp_path) == rundir.UNFINISHED


@pytest.mark.parametrize("args", [["seed=3"], ["seed=1"], ["-m", "seed=1,3"]])
def test_a_fresh_run_into_a_run_dir_is_refused_and_changes_nothing(finished, args):
  before = snapshot(finished)
  key = "hydra.sweep.dir" if "-m" in args else "hydra.run.dir"
  target = finished.parent if "-m" in args else finished
  p = cli([*ARGS, *args, f"{key}={target}"])
  assert p.returncode == 2
  line = f"warpevo-train: error: '{finished}' holds a finished run (summary.json); extend it with resume={finished} budget_steps=..., or choose a new directory"
  assert errors(p) == [line]
  assert snapshot(finished) == before


def test_auto_resume_on_a_finished_run_does_nothing(finished):
  before = snapshot(finished)
  p = cli([*ARGS, f"hydra.run.dir={finished}", "auto_resume=true"])
  assert p.returncode == 0, p.stderr
  assert p.stdout.strip() == f"warpevo-train: {rundir.finished_note(str(finished))}"
  assert snapshot(finished) == before


def test_a_run_stopped_before_its_first_checkpoint(finished, tmp_path):
  for s in (1, 2):
    only_run_message(finished / f"seed_{s}.mcap", tmp_path / f"seed_{s}.mcap")
  p = cli([*ARGS, f"resume={tmp_path}"])
  assert p.returncode == 2
  assert errors(p) == [
    f"warpevo-train: error: resume='{tmp_path}': nothing was trained yet (the run stopped before its first checkpoint); "
    "start it again with its command and auto_resume=true"
  ]
  p = cli([*ARGS, f"hydra.run.dir={tmp_path}"])
  assert p.returncode == 2 and "stopped before its first checkpoint; start it again with auto_resume=true" in p.stderr
  p = cli([*ARGS, f"hydra.run.dir={tmp_path}", "auto_resume=true"])  # a requeued job: it starts afresh
  assert p.returncode == 0, p.stderr
  assert "starting it afresh" in p.stdout
  for s in (1, 2):
    a, b = read(str(finished / f"seed_{s}.mcap")), read(str(tmp_path / f"seed_{s}.mcap"))
    assert [g["post_fitness"] for g in a.generations] == [g["post_fitness"] for g in b.generations]


def test_resume_restarts_a_replication_without_checkpoint_beside_one_that_has(finished, tmp_path):
  """Replications keep their own pace: a kill can leave one checkpointed and another not yet."""
  rec = read(str(finished / "seed_1.mcap"))
  continue_log(str(tmp_path / "seed_1.mcap"), rec.messages, 3).close()
  only_run_message(finished / "seed_2.mcap", tmp_path / "seed_2.mcap")
  p = cli([*ARGS, f"resume={tmp_path}"])
  assert p.returncode == 0, p.stderr
  for s in (1, 2):
    a, b = read(str(finished / f"seed_{s}.mcap")), read(str(tmp_path / f"seed_{s}.mcap"))
    assert [g["generation"] for g in b.generations] == [1, 2, 3, 4, 5]
    assert [g["post_fitness"] for g in a.generations] == [g["post_fitness"] for g in b.generations]
    assert a.summary["best_post_theta"] == b.summary["best_post_theta"]
