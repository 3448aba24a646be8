"""Datasets (warpevo.dataset, warpevo-export --dataset): what they keep, that they load without pickle, and
that warpevo-report gives from one what it gives from the run dir it was made of."""

import numpy as np
import pytest
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from warpevo import dataset
from warpevo.conf import CONF_DIR
from warpevo.config import register
from warpevo.job import run
from warpevo.policies import best_policy
from warpevo.tools import behaviours, export, report


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
  """Three tiny Hopper replications of one condition, finished."""
  root = tmp_path_factory.mktemp("ds")
  register()
  with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
    overrides = ["replications=3", "max_generations=6", "es.pairs=2", "env.max_steps=25", "device=cpu", "quiet=true"]
    cfg = OmegaConf.to_object(compose("config", overrides))
  run(cfg, str(root / "run"))
  return root / "run"


def test_kept_generations_are_every_kth_the_tail_and_the_changes_of_the_best():
  """Hand-worked: running best None, 1, 1, 2, 2, 2, 2 with every 3 and tail 2 keeps generation indices
  0 and 1 and 3 (changes), 2 and 5 (every 3rd), 5 and 6 (the tail)."""
  gens = [{"best_post_fitness": b} for b in (None, 1.0, 1.0, 2.0, 2.0, 2.0, 2.0)]
  assert dataset.kept(gens, 3, 2) == [0, 1, 2, 3, 5, 6]


def test_dataset_round_trip(run_dir, tmp_path):
  """Every replication's policy, result and kept generations come back exactly, the file loads without
  pickle, and the stored replay is the one behaviours.replay_condition gives."""
  out = tmp_path / "c.npz"
  assert export.main(["--dataset", str(run_dir), str(out), "--episodes", "2", "--every", "2", "--tail", "2"]) == 0
  with np.load(out, allow_pickle=False) as z:
    assert str(z["format"]) == dataset.FORMAT and z["theta"].shape[0] == 3
  (groups, _) = report.collect([str(run_dir)])
  (logs,) = groups.values()
  recs, stored = dataset.read(str(out))
  assert [r.run["seed"] for r in recs] == [r.run["seed"] for r in logs] == [1, 2, 3]
  for mine, log in zip(recs, logs):
    for a, b in zip(best_policy(mine), best_policy(log)):
      np.testing.assert_array_equal(a, b)
    assert mine.summary["best_post_fitness"] == log.summary["best_post_fitness"] and mine.config == log.config
    want = [log.generations[i] for i in dataset.kept(log.generations, 2, 2)]
    assert [g["generation"] for g in mine.generations] == [g["generation"] for g in want]
    assert [g["best_post_fitness"] for g in mine.generations] == [g["best_post_fitness"] for g in want]
    assert [g["returns_by_behaviour"] for g in mine.generations] == [g["returns_by_behaviour"] for g in want]
  replayed = behaviours.replay_condition(logs, 2, "cpu")
  assert stored.majority == replayed.majority and stored.counts == replayed.counts and stored.means == replayed.means


def test_report_from_a_dataset_is_the_report_from_its_run_dir(run_dir, tmp_path, monkeypatch):
  """The tables (fitness, U tests, returns by behaviour, what the policies do) from the dataset are those
  from the logs, and --behaviours at the stored episodes reads the dataset instead of replaying."""
  out = tmp_path / "c.npz"
  assert export.main(["--dataset", str(run_dir), str(out), "--episodes", "2"]) == 0
  assert report.main([str(run_dir), "--out", str(tmp_path / "logs"), "--behaviours", "--episodes", "2", "--window", "3"]) == 0

  def no_replay(*args, **kwargs):
    raise AssertionError("replayed a policy the dataset stores")

  monkeypatch.setattr(behaviours, "replay_condition", no_replay)
  assert report.main([str(out), "--out", str(tmp_path / "ds"), "--behaviours", "--episodes", "2", "--window", "3"]) == 0
  a, b = ((tmp_path / d / "report.md").read_text().split("Typical replication")[0] for d in ("logs", "ds"))
  assert a == b and "| hopper | standard | paired | 3 |" in a


def test_export_dataset_errors(run_dir, tmp_path, capsys):
  """A file where a run dir is wanted, a bad count or a file that is no dataset: exit 2 with one line; a dir
  above one condition's run dir exports it."""
  assert export.main(["--dataset", str(run_dir / "seed_1.mcap"), str(tmp_path / "x.npz")]) == 2
  assert "is not a directory" in capsys.readouterr().err
  assert export.main(["--dataset", str(run_dir), str(tmp_path / "x.npz"), "--every", "0"]) == 2
  assert "--every=0 must be >= 1" in capsys.readouterr().err
  assert export.main(["--dataset", str(run_dir.parent), str(tmp_path / "x.npz")]) == 0  # one condition below it
  assert report.main([str(tmp_path / "x.npz"), "--out", str(tmp_path / "r")]) == 0
  bad = tmp_path / "bad.npz"
  np.savez(bad, theta=np.zeros(3))
  assert report.main([str(bad)]) == 2
  assert "is not a warpevo dataset" in capsys.readouterr().err
  assert report.main([str(tmp_path), "--out", str(tmp_path / "r2")]) == 0  # in a dir, an npz of another kind is passed over
  assert "| hopper | standard | paired | 3 |" in (tmp_path / "r2" / "report.md").read_text()


def test_the_study_page_is_the_report_of_the_study_dataset(tmp_path):
  """docs/study.md's rows for strategy 1's Hopper condition are what warpevo-report prints from
  study/hopper_per_behaviour_standard.npz alone (fitness, returns and falls by behaviour, what the policies do under each command and both)."""
  from pathlib import Path

  root = Path(__file__).resolve().parents[1]
  assert (
    report.main([str(root / "study" / "hopper_per_behaviour_standard.npz"), "--out", str(tmp_path), "--behaviours", "--episodes", "8", "--below", "70", "300"])
    == 0
  )
  rows = [
    line
    for line in (tmp_path / "report.md").read_text().splitlines()
    if line.startswith(("| hopper | standard | per_behaviour |", "| hopper / standard / per_behaviour | "))
  ]
  page = (root / "docs" / "study.md").read_text()
  assert len(rows) == 6  # fitness, returns by behaviour, two commands, both commands, the typical replication
  for row in rows[:5]:
    assert row in page
