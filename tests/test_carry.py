"""warpevo-carry: a run continued through its stub and merged back ends with the logs that resuming the run
dir itself writes (CPU, same seeds); the stub holds one checkpoint per replication; merging twice changes
nothing; a segment of another run is refused with the run dir untouched."""

import json
import lzma
import os
import shutil
import subprocess
import sys

import pytest

from warpevo import carry, resume, state
from warpevo.log.reader import read
from warpevo.tools import carry as carry_tool
from warpevo.tools.train import run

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

  from warpevo.cli import CONF_DIR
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


def _tabled(g):
  """A /generation message's fields that a history table keeps (warpevo.state.HISTORY), rounded as it rounds them,
  less the seed and its clock (wall.total)."""
  return state._row(0, g)[1:-1]


def test_a_saved_state_restores_the_run_and_continues_as_its_run_dir(finished, tmp_path, capsys):
  """save/restore (warpevo.state): progress counts each table's steps; the restored logs hold the run's config,
  its generations' tabled fields and its last checkpoint; continued through the state's stub and saved, then
  restored and resumed, the run ends where resuming the run dir itself does; restored after a segment that
  finished, each log holds the /summary that training wrote, so it reads as finished."""
  st, direct = tmp_path / "state", tmp_path / "direct"
  assert carry_tool.main(["save", str(finished), str(st)]) == 0
  assert [p.name for p in (st / "history").iterdir()] == ["0001.csv.xz"]
  assert state.save(str(finished), str(st)) is None  # held already: nothing written
  assert [p.name for p in (st / "history").iterdir()] == ["0001.csv.xz"]
  for s in SEEDS:
    assert read(str(st / "stub" / f"seed_{s}.mcap")).checkpoints == [read(str(finished / f"seed_{s}.mcap")).checkpoints[-1]]

  segment = tmp_path / "segment"
  shutil.copytree(st / "stub", segment)  # what a session carries to the device
  _resume(segment, "max_generations=7")
  assert state.save(str(segment), str(st)) == str(st / "history" / "0002.csv.xz")
  rows = lzma.decompress((st / "history" / "0002.csv.xz").read_bytes()).decode().splitlines()
  assert rows[0].split(",") == list(state.HISTORY) and [r.split(",")[:2] for r in rows[1:]] == [[str(s), str(g)] for s in SEEDS for g in (5, 6, 7)]
  prog, budget = state.progress(str(st)), read(str(finished / "seed_1.mcap")).config["budget_steps"]
  after = [{s: read(str(d / f"seed_{s}.mcap")).generations[-1]["steps"] for s in SEEDS} for d in (finished, segment)]
  assert (prog.budget, prog.tables, prog.steps) == (budget, ["0001", "0002"], after)
  assert prog.fraction(1) == sum(after[1].values()) / (2 * budget) and prog.left(1) == 2 * budget - sum(after[1].values())
  capsys.readouterr()
  assert carry_tool.main(["progress", str(st)]) == 0
  out = capsys.readouterr().out.splitlines()
  assert out[:3] == ["table state", f"0001  {prog.fraction(0):>5.1%}", f"0002  {prog.fraction(1):>5.1%}"]
  assert out[-1] == f"all 1: {prog.left(1) / 1e9:.2f}G steps left"

  shutil.copytree(finished, direct)
  _resume(direct, "max_generations=7")
  restored = tmp_path / "restored"
  assert carry_tool.main(["restore", str(st), str(restored)]) == 0
  for s in SEEDS:
    want, got = read(str(direct / f"seed_{s}.mcap")), read(str(restored / f"seed_{s}.mcap"))
    assert got.run == want.run and _no_clocks(got.checkpoints) == _no_clocks([want.checkpoints[-1]])
    assert [_tabled(g) for g in got.generations] == [_tabled(g) for g in want.generations]
    trained = read(str(finished / f"seed_{s}.mcap")).generations + read(str(segment / f"seed_{s}.mcap")).generations
    assert [state._cell(g["wall"]["total"]) for g in got.generations] == [state._cell(g["wall"]["total"]) for g in trained]
    assert got.best_post_fitness == want.best_post_fitness and got.returns_by_behaviour(3) == pytest.approx(want.returns_by_behaviour(3), rel=1e-5)
    assert dict(carry.metadata(got.path))["warpevo.restored"]["fields"] == ",".join(state.HISTORY)
    assert got.complete and _no_clocks(got.summary) == _no_clocks(want.summary)
  assert (restored / "summary.json").read_text() == (segment / "summary.json").read_text()

  _resume(direct, "max_generations=9")
  _resume(restored, "max_generations=9")
  for s in SEEDS:
    want, got = read(str(direct / f"seed_{s}.mcap")), read(str(restored / f"seed_{s}.mcap"))
    assert _no_clocks(got.checkpoints[-1]) == _no_clocks(want.checkpoints[-1]) and got.summary["generations"] == 9


def test_save_refuses_what_does_not_continue_and_restore_a_gap(finished, tmp_path, capsys):
  st, other, restored = tmp_path / "state", tmp_path / "other", tmp_path / "restored"
  shutil.copytree(finished, other)
  _resume(other, "max_generations=6")  # continued from the run dir, not from the state's stub
  stub = tmp_path / "stub"
  carry.stub(str(other), str(stub))
  _resume(stub, "max_generations=8")
  with pytest.raises(ValueError, match=r"save: .* holds no stub, and .* did not train from scratch \(seeds \[1, 2\]\): save its run dir's first segment first"):
    state.save(str(stub), str(st))
  assert not st.exists()
  state.save(str(finished), str(st))
  before = _files(st)
  with pytest.raises(
    ValueError,
    match=r"save: .*seed_1.mcap does not continue .*stub/seed_1.mcap: its first checkpoint \(generation 6\) is not that log's last \(generation 4\); save only what a stub of this state trained",
  ):
    state.save(str(stub), str(st))
  assert _files(st) == before
  assert carry_tool.main(["progress", str(restored)]) == 2
  assert (
    capsys.readouterr().err
    == f"warpevo-carry: error: progress: {str(restored)!r} holds no saved state (stub/ and history/, as warpevo-carry save writes them)\n"
  )
  (st / "history" / "0001.csv.xz").rename(st / "history" / "0007.csv.bak")
  with pytest.raises(ValueError, match=r"history of seed 1 is not generations 1–4 \(its stub's checkpoint\) but 0 rows"):
    state.restore(str(st), str(restored))
  assert not restored.exists()


def test_save_numbers_a_table_by_the_study_s_save(finished, tmp_path, capsys):
  """save --table N: a condition that sat out saves keeps its tables numbered by the study's; a number not
  after the state's last table is refused before anything is written; restore and progress read the gap."""
  st, restored = tmp_path / "state", tmp_path / "restored"
  assert carry_tool.main(["save", str(finished), str(st), "--table", "3"]) == 0
  segment = tmp_path / "segment"
  shutil.copytree(st / "stub", segment)
  _resume(segment, "max_generations=6")
  before = _files(st)
  capsys.readouterr()
  assert carry_tool.main(["save", str(segment), str(st), "--table", "3"]) == 2
  assert capsys.readouterr().err == f"warpevo-carry: error: save: table number 3 is not in 4–9999 (after {str(st)!r}'s last table, 0003)\n"
  assert _files(st) == before
  assert state.save(str(segment), str(st), 5) == str(st / "history" / "0005.csv.xz")
  assert state.save(str(segment), str(st), 5) is None  # held already: the same number again writes nothing
  assert state.progress(str(st)).tables == ["0003", "0005"]
  state.restore(str(st), str(restored))
  for s in SEEDS:
    got, want = read(str(restored / f"seed_{s}.mcap")), read(str(segment / f"seed_{s}.mcap"))
    assert [g["generation"] for g in got.generations] == list(range(1, 7)) and _no_clocks(got.checkpoints) == _no_clocks([want.checkpoints[-1]])


def test_save_takes_a_segment_whose_finished_replications_sat_out(finished, tmp_path):
  """A replication at its budget trains no more: a segment that trained the others is saved, with no rows for
  it; one that holds a replication short of its limits but untrained is refused, with nothing written. Restored
  while unfinished, no log reads as finished."""
  st, restored = tmp_path / "state", tmp_path / "restored"
  state.save(str(finished), str(st))
  first = tmp_path / "first"  # stopped by its wall limit: short of max_generations=9
  shutil.copytree(st / "stub", first)
  _resume(first, "max_generations=9", "wall_limit=1e-6")
  state.save(str(first), str(st))
  state.restore(str(st), str(tmp_path / "cut"))
  assert not (tmp_path / "cut" / "summary.json").exists() and not any(read(str(tmp_path / "cut" / f"seed_{s}.mcap")).complete for s in SEEDS)
  stub = {s: read(str(st / "stub" / f"seed_{s}.mcap")) for s in SEEDS}
  steps = {s: rec.checkpoints[-1]["steps"] for s, rec in stub.items()}
  done, short = max(steps, key=steps.get), min(steps, key=steps.get)
  assert steps[done] > steps[short] and stub[short].checkpoints[-1]["generation"] < 9

  untrained = tmp_path / "untrained"
  shutil.copytree(st / "stub", untrained)
  _resume(untrained, "max_generations=9")
  shutil.copy(st / "stub" / f"seed_{short}.mcap", untrained / f"seed_{short}.mcap")
  before = _files(st)
  with pytest.raises(ValueError, match=rf"save: .* holds the state's last generations for seeds \[{short}\] only, and they are short of their limits"):
    state.save(str(untrained), str(st))
  assert _files(st) == before

  segment = tmp_path / "segment"
  shutil.copytree(st / "stub", segment)
  _resume(segment, f"budget_steps={steps[done]}")
  got = resume.load(str(segment))
  start, trained = stub[short].checkpoints[-1]["generation"], [g["generation"] for g in got[short].generations]
  assert got[done].generations == [] and trained[0] == start + 1
  assert state.save(str(segment), str(st)) == str(st / "history" / "0003.csv.xz")
  state.restore(str(st), str(restored))
  for s, last in ((done, stub[done].checkpoints[-1]["generation"]), (short, trained[-1])):
    assert [g["generation"] for g in read(str(restored / f"seed_{s}.mcap")).generations] == list(range(1, last + 1))


def test_segment_stats_counts_what_a_segment_added(finished, tmp_path, capsys):
  """tools/segment_stats: a run from scratch counts all it trained; a stub resumed, only what came after the stub."""
  from tools import segment_stats

  stub = tmp_path / "stub"
  carry.stub(str(finished), str(stub))
  _resume(stub, "max_generations=7")
  full = [read(str(finished / f"seed_{s}.mcap")) for s in SEEDS]
  seg = [read(str(stub / f"seed_{s}.mcap")) for s in SEEDS]
  a, b = segment_stats.segment(str(finished)), segment_stats.segment(str(stub))
  assert (a.steps, a.generations, a.replications) == (sum(r.generations[-1]["steps"] for r in full), 8, 2)
  assert a.seconds == max(r.generations[-1]["wall"]["total"] for r in full)
  assert b.steps == sum(s.generations[-1]["steps"] - f.checkpoints[-1]["steps"] for f, s in zip(full, seg)) and b.generations == 6
  assert b.seconds == max(s.generations[-1]["wall"]["total"] - f.checkpoints[-1]["wall_time"] for f, s in zip(full, seg))
  assert segment_stats.main([str(finished), str(stub)]) == 0
  out = capsys.readouterr().out.splitlines()
  assert (
    out[-1]
    == f"all 2: {(a.steps + b.steps) / 1e6:.1f}M steps in {max(a.seconds, b.seconds):.1f} s, {(a.steps + b.steps) / max(a.seconds, b.seconds) / 1e3:.1f}k steps/s"
  )
  idle = tmp_path / "idle"  # a finished run's stub, not trained (as study_segment.sh copies it)
  carry.stub(str(finished), str(idle))
  assert segment_stats.segment(str(idle)).generations == 0 and segment_stats.main([str(idle)]) == 0
  assert capsys.readouterr().out.splitlines() == [f"{idle}: nothing trained", "all 1: 0.0M steps in 0.0 s"]


def test_study_segment_chains_calls_and_keeps_going_past_a_finished_condition(tmp_path):
  """tools/study_segment.sh as a session runs it: a first call trains two conditions from scratch (one
  shared batch) until one of them finishes; a second starts from the first's run dirs and trains only the
  other, copying the finished one as it is; joined up, saved and restored by tools/study_home.sh, each holds
  every generation once, its table numbered by the study's save (one sat out the first). With an
  override the finished one is tried too and refused before anything trains (exit 2, naming it); the
  copies come out as they started."""
  conditions = tmp_path / "conditions.txt"
  common = "env=hopper es.pairs=2 env.max_steps=20 device=cpu replications=2"
  conditions.write_text(f"# two conditions\na {common} strategy=paired max_generations=2\nb {common} strategy=per_behaviour network=gated\n")
  script = os.path.join(os.path.dirname(carry.__file__), "..", "tools", "study_segment.sh")
  env = os.environ | {"PATH": os.path.dirname(sys.executable) + os.pathsep + os.environ["PATH"]}

  def call(state, out, wall, *overrides):
    return subprocess.run(
      ["bash", script, str(conditions), str(tmp_path / state), str(tmp_path / out), str(wall), *overrides], capture_output=True, text=True, env=env
    )

  def generations(d, name):
    return [[g["generation"] for g in read(str(tmp_path / d / name / f"seed_{s}.mcap")).generations] for s in SEEDS]

  (tmp_path / "none").mkdir()
  # wall_limit counts from the built batch, its first control steps' capture included: 10 s leaves a (two
  # generations of 20 steps) time to finish on a loaded 2-core machine, where 3 s once did not (a CI clone
  # beside two trainings); a replication between generations at the limit starts no other.
  assert call("none", "s1", 10).returncode == 0
  first = generations("s1", "b")
  second = call("s1", "s2", 2)
  assert second.returncode == 0 and "a: finished, not trained" in second.stdout, second.stderr[-2000:]
  assert generations("s2", "a") == [[], []]
  home_conditions = tmp_path / "home.txt"  # and one condition no segment holds
  home_conditions.write_text(conditions.read_text() + f"c {common}\n")
  home = os.path.join(os.path.dirname(script), "study_home.sh")

  def back_home(conditions_file):
    args = [str(conditions_file), str(tmp_path / "state"), str(tmp_path / "restored"), str(tmp_path / "s1"), str(tmp_path / "s2")]
    return subprocess.run(["bash", home, *args], capture_output=True, text=True, env=env)

  only_a = tmp_path / "only_a.txt"  # a first save that b sits out: b's first table is the study's second save
  only_a.write_text(conditions.read_text().splitlines()[1] + "\n")
  assert back_home(only_a).stdout.startswith("save 0001\n")
  back = back_home(home_conditions)
  assert back.returncode == 0 and "c: in no segment, left as it was" in back.stdout, back.stderr[-2000:]
  assert back.stdout.startswith("save 0002\n") and "holds" in back.stdout  # a: saved before, nothing written
  assert [os.listdir(tmp_path / "state" / n / "history") for n in "ab"] == [["0001.csv.xz"], ["0002.csv.xz"]]
  assert generations("s1", "a") == generations("restored", "a") == [[1, 2], [1, 2]]
  merged = generations("s1", "b")
  assert all(m == list(range(1, len(m) + 1)) and len(m) > len(f) for m, f in zip(merged, first))
  assert generations("restored", "b") == merged and not (tmp_path / "state" / "c").exists()
  third = call("s1", "s3", 2, "rollout.share=false")
  assert third.returncode == 2 and "/a': the run already finished" in third.stderr, third.stderr[-2000:]
  assert generations("s3", "a") == generations("s3", "b") == [[], []]
