"""warpevo-carry: a run continued through its stub and merged back ends with the logs that resuming the run
dir itself writes (CPU, same seeds); the stub holds one checkpoint per replication; merging twice changes
nothing; a segment of another run is refused with the run dir untouched."""

import json
import shutil

import pytest

from warpevo import carry, resume
from warpevo.job import run
from warpevo.log.reader import read
from warpevo.tools import carry as carry_tool

ARGS = ["replications=2", "max_generations=4", "es.pairs=2", "env.max_steps=25", "checkpoint_every=2", "device=cpu", "quiet=true"]
SEEDS = (1, 2)


def _no_clocks(x):
  """A message without its clocks (wall times, Foxglove timestamps: they differ between two runs of the same work)."""
  if isinstance(x, dict):
    return {k: _no_clocks(v) for k, v in x.items() if k not in ("wall", "wall_time", "timestamp")}
  if isinstance(x, list):
    return [_no_clocks(v) for v in x]
  return x


def _content(run_dir):
  """Per seed: every message's topic and clock-free data in file order, and the summary's replications."""
  logs = {s: [(t, _no_clocks(d)) for t, _, d in read(str(run_dir / f"seed_{s}.mcap")).messages] for s in SEEDS}
  summary = run_dir / "summary.json"
  return logs, _no_clocks(json.loads(summary.read_text())["replications"]) if summary.exists() else None


def _files(d):
  """Every file under d, byte for byte, by its path below d: what a refused command must leave as it was."""
  return {p.relative_to(d): p.read_bytes() for p in d.rglob("*") if p.is_file()}


def _resume(run_dir, *overrides):
  records = resume.load(str(run_dir))
  run(resume.resolve(records, list(overrides), False), str(run_dir), records)


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
  """A finished 4-generation run (checkpoints at 2 and 4)."""
  from hydra import compose, initialize_config_dir
  from omegaconf import OmegaConf

  from warpevo.conf import CONF_DIR
  from warpevo.config import register

  register()
  with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
    cfg = OmegaConf.to_object(compose("config", ARGS))
  d = tmp_path_factory.mktemp("carry") / "run"
  run(cfg, str(d))
  return d


def test_stub_holds_the_run_and_its_last_checkpoint(finished, tmp_path):
  carry.stub(str(finished), str(tmp_path / "stub"))
  for s in SEEDS:
    full, st = read(str(finished / f"seed_{s}.mcap")), read(str(tmp_path / "stub" / f"seed_{s}.mcap"))
    assert [c["generation"] for c in full.checkpoints] == [2, 4]
    assert st.run == full.run and st.checkpoints == [full.checkpoints[-1]] and st.generations == []
  assert (tmp_path / "stub" / "summary.json").read_text() == (finished / "summary.json").read_text()


def test_continued_through_the_stub_equals_resumed_in_place(finished, tmp_path):
  direct, carried, stub = tmp_path / "direct", tmp_path / "carried", tmp_path / "stub"
  shutil.copytree(finished, direct)
  shutil.copytree(finished, carried)
  _resume(direct, "max_generations=7")
  assert carry_tool.main(["stub", str(carried), str(stub)]) == 0
  _resume(stub, "max_generations=7")
  assert carry_tool.main(["merge", str(stub), str(carried)]) == 0
  want, got = _content(direct), _content(carried)
  assert got == want
  gens = [g["generation"] for g in read(str(carried / "seed_1.mcap")).generations]
  assert gens == list(range(1, 8))  # every generation once: 1–4 from the run dir, 5–7 from the stub
  assert got[1][0]["generations"] == 7

  before = {s: (carried / f"seed_{s}.mcap").read_bytes() for s in SEEDS}
  assert carry.merge(str(stub), str(carried)) == []  # merged before: nothing rewritten
  assert {s: (carried / f"seed_{s}.mcap").read_bytes() for s in SEEDS} == before


def test_an_unfinished_segment_removes_the_extended_runs_summary(finished, tmp_path):
  carried, stub = tmp_path / "carried", tmp_path / "stub"
  shutil.copytree(finished, carried)
  carry.stub(str(carried), str(stub))
  _resume(stub, "max_generations=9", "wall_limit=1e-9")  # one more generation, then a clean stop
  carry.merge(str(stub), str(carried))
  assert not (carried / "summary.json").exists()
  assert [r.checkpoints[-1]["generation"] for r in resume.load(str(carried)).values()] == [5, 5]


def test_merge_refuses_a_segment_of_another_run(finished, tmp_path, capsys):
  other, stub = tmp_path / "other", tmp_path / "stub"
  shutil.copytree(finished, other)
  _resume(other, "max_generations=6")  # continued elsewhere: its last checkpoint is no longer the stub's
  carry.stub(str(finished), str(stub))
  _resume(stub, "max_generations=5")
  before = {p.name: p.read_bytes() for p in other.iterdir() if p.is_file()}
  assert carry_tool.main(["merge", str(stub), str(other)]) == 2
  err = capsys.readouterr().err.strip()
  assert err == (
    f"warpevo-carry: error: merge: {stub}/seed_1.mcap does not continue {other}/seed_1.mcap: its first checkpoint (generation 4) "
    "is not that log's last (generation 6); merge only what a stub of this run dir trained"
  )
  assert {p.name: p.read_bytes() for p in other.iterdir() if p.is_file()} == before


def test_a_cut_segment_merges_what_it_holds(finished, tmp_path):
  """A segment log cut short (a call killed mid-write) merges up to its last complete chunk, as resume reads it."""
  carried, stub = tmp_path / "carried", tmp_path / "stub"
  shutil.copytree(finished, carried)
  carry.stub(str(carried), str(stub))
  _resume(stub, "max_generations=12")
  (stub / "summary.json").unlink()  # a killed call writes none
  for s in SEEDS:
    p = stub / f"seed_{s}.mcap"
    p.write_bytes(p.read_bytes()[: p.stat().st_size // 3])
  cut = {s: read(str(stub / f"seed_{s}.mcap")) for s in SEEDS}
  assert all(r.truncated and 0 < len(r.generations) < 8 for r in cut.values())
  carry.merge(str(stub), str(carried))
  for s in SEEDS:
    merged = read(str(carried / f"seed_{s}.mcap"))
    assert merged.truncated is None
    assert [g["generation"] for g in merged.generations] == list(range(1, 5 + len(cut[s].generations)))
    assert merged.checkpoints[-1] == cut[s].checkpoints[-1]
  assert not (carried / "summary.json").exists()


def test_compact_keeps_every_message_in_fewer_bytes(finished, tmp_path):
  d = tmp_path / "run"
  shutil.copytree(finished, d)
  _resume(d, "max_generations=12")  # eight generations more, each closing its own chunk

  def content(s):
    path = str(d / f"seed_{s}.mcap")
    return read(path).messages, carry.metadata(path)

  before = {s: content(s) for s in SEEDS}
  sizes = {s: (d / f"seed_{s}.mcap").stat().st_size for s in SEEDS}
  assert carry_tool.main(["compact", str(d)]) == 0
  for s in SEEDS:
    assert content(s) == before[s]  # messages with their log times, and metadata
    assert (d / f"seed_{s}.mcap").stat().st_size < sizes[s]
    assert read(str(d / f"seed_{s}.mcap")).complete
