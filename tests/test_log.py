"""Run logs and the tools that read them: MCAP round trip (official reader, CRCs, pymcap-cli doctor),
cut files, inspect, report (statistics against scipy), replay (reproduces the logged post-evaluation)."""

import json
import shutil
import subprocess

import numpy as np
import pytest
from hydra import compose, initialize_config_dir
from mcap.reader import make_reader
from mcap.records import Chunk, Message
from mcap.stream_reader import StreamReader, breakup_chunk
from omegaconf import OmegaConf
from scipy import stats as sps

from warpevo.analysis import behaviour_matrix, differentiation, separation
from warpevo.conf import CONF_DIR
from warpevo.config import register
from warpevo.job import run
from warpevo.log import arrays
from warpevo.log.reader import read
from warpevo.stats import Summary, compare
from warpevo.tools import inspect_run, replay, report


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
  """Two conditions × two seeds of tiny Hopper runs (one batched run per condition)."""
  root = tmp_path_factory.mktemp("runs")
  register()
  for strategy in ("paired", "per_behaviour"):
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
      cfg = OmegaConf.to_object(
        compose(
          "config",
          [f"strategy={strategy}", "replications=2", "max_generations=3", "es.pairs=2", "env.max_steps=25", "device=cpu", "quiet=true", "checkpoint_every=1"],
        )
      )
    run(cfg, str(root / strategy))
  return root


def test_round_trip_with_official_reader(runs):
  path = runs / "paired" / "seed_2.mcap"
  summary = json.loads((runs / "paired" / "summary.json").read_text())["replications"][1]
  with open(path, "rb") as f:
    reader = make_reader(f, validate_crcs=True)
    msgs = [(ch.topic, json.loads(m.data)) for _, ch, m in reader.iter_messages()]
    s = reader.get_summary()
  assert s.statistics.message_count == len(msgs) and s.statistics.chunk_count >= 5
  assert {c.compression for c in s.chunk_indexes} == {"zstd"}
  gens = [m for t, m in msgs if t == "/generation"]
  assert [g["generation"] for g in gens] == [1, 2, 3]
  final = [m for t, m in msgs if t == "/summary"][0]
  assert {k: final[k] for k in summary} == summary
  theta = arrays.decode(final["best_post_theta"], shape=(1053,))
  assert np.isfinite(theta).all()
  rollouts = [m for t, m in msgs if t == "/rollout"]
  assert [r["behaviour"] for r in rollouts] == [1, 2]
  assert arrays.decode(rollouts[0]["torso"]).shape == (rollouts[0]["length"], 6)
  assert sum(t == "/foxglove/transforms" for t, _ in msgs) == sum(r["length"] for r in rollouts)


def test_pymcap_cli_doctor_passes(runs):
  exe = shutil.which("pymcap-cli")
  if exe is None:
    pytest.skip("pymcap-cli not installed")
  p = subprocess.run([exe, "doctor", str(runs / "paired" / "seed_1.mcap")], capture_output=True, text=True)
  assert p.returncode == 0 and "passed MCAP doctor checks" in " ".join(p.stdout.split())
  p = subprocess.run([exe, "info", str(runs / "paired" / "seed_1.mcap")], capture_output=True, text=True)
  assert p.returncode == 0 and "warpevo" in p.stdout


def test_cut_file_keeps_every_complete_chunk(runs, tmp_path):
  """Cut at the end of each chunk, and at a random point inside the next: every message of the complete
  chunks is read back, nothing more."""
  path = runs / "paired" / "seed_1.mcap"
  data = path.read_bytes()
  with open(path, "rb") as f:
    chunks = sorted(make_reader(f).get_summary().chunk_indexes, key=lambda c: c.chunk_start_offset)
  with open(path, "rb") as f:
    per_chunk = [sum(isinstance(r, Message) for r in breakup_chunk(c)) for c in StreamReader(f, emit_chunks=True).records if isinstance(c, Chunk)]
  assert len(per_chunk) == len(chunks) >= 5
  rng = np.random.default_rng(0)
  for i, c in enumerate(chunks[:-1]):
    end, next_end = c.chunk_start_offset + c.chunk_length, chunks[i + 1].chunk_start_offset + chunks[i + 1].chunk_length
    for cut in {end, int(rng.integers(end, next_end))}:
      (tmp_path / "cut.mcap").write_bytes(data[:cut])
      rec = read(str(tmp_path / "cut.mcap"))
      assert sum(rec.counts.values()) == sum(per_chunk[: i + 1]) and not rec.complete


@pytest.mark.parametrize("stride", [pytest.param(1, marks=pytest.mark.slow), 61])
def test_a_log_cut_at_every_byte_of_its_last_three_chunks_reads_without_a_traceback(runs, tmp_path, stride):
  """Every byte (the soak, -m slow; ~90 s on the CPU) or every 61st (the default suite)."""
  path = runs / "paired" / "seed_1.mcap"
  data = path.read_bytes()
  with open(path, "rb") as f:
    chunks = sorted(make_reader(f).get_summary().chunk_indexes, key=lambda c: c.chunk_start_offset)
  start = chunks[-3].chunk_start_offset
  full = read(str(path))
  for cut in range(start, len(data) + 1, stride):
    (tmp_path / "cut.mcap").write_bytes(data[:cut])
    rec = read(str(tmp_path / "cut.mcap"))
    assert rec.run == full.run and rec.generations == full.generations[: len(rec.generations)]
    assert rec.truncated is None or rec.truncated == "the file ends inside a record: cut short"


def rewritten(src, dst, change):
  """src's messages written anew to dst, each (topic, data) passed through change first (None drops it)."""
  from warpevo.log.writer import RunLog

  log = RunLog(str(dst))
  for topic, t, data in read(str(src)).messages:
    out = change(topic, dict(data))
    if out is not None:
      log._writer.add_message(log._channels[topic], log_time=t, publish_time=t, data=out if isinstance(out, bytes) else json.dumps(out).encode())
  log.close()
  return read(str(dst))


@pytest.mark.parametrize(
  "change,why",
  [
    (lambda t, d: {k: v for k, v in d.items() if k != "steps"} if t == "/generation" else d, "/generation message 1 is malformed: no 'steps'"),
    (lambda t, d: d | {"steps": "many"} if t == "/generation" else d, "/generation message 1 is malformed: 'steps' is 'many', not of type integer"),
    (lambda t, d: b"{not json" if t == "/generation" else d, "/generation message 1 is not JSON"),
    (lambda t, d: [1, 2] if t == "/checkpoint" else d, "/checkpoint message 1 is malformed: a JSON list, not an object"),
  ],
)
def test_a_malformed_message_ends_the_reading_in_one_line(runs, tmp_path, change, why, capsys):
  rec = rewritten(runs / "paired" / "seed_1.mcap", tmp_path / "bad.mcap", change)
  assert rec.truncated == why and rec.run is not None
  assert inspect_run.main([str(tmp_path / "bad.mcap")]) == 0  # what came before it is shown
  assert why in capsys.readouterr().out


def test_a_log_from_a_newer_warpevo_is_named_as_such(runs, tmp_path, monkeypatch, capsys):
  from warpevo.log import schemas

  monkeypatch.setattr(schemas, "SCHEMA_VERSION", 99)
  rewritten(runs / "paired" / "seed_1.mcap", tmp_path / "new.mcap", lambda t, d: d)
  monkeypatch.undo()
  rec = read(str(tmp_path / "new.mcap"))
  assert rec.run is None
  assert rec.truncated == f"written by a newer warpevo (log schema v99; this one reads up to v{schemas.SCHEMA_VERSION}): upgrade warpevo to read it"
  assert inspect_run.main([str(tmp_path / "new.mcap")]) == 2
  err = capsys.readouterr().err.strip().splitlines()
  assert err == [f"warpevo-inspect: error: '{tmp_path / 'new.mcap'}' is not a readable warpevo run log ({rec.truncated})"]


def test_arrays_are_checked():
  a = np.arange(6, dtype=np.float32).reshape(2, 3)
  np.testing.assert_array_equal(arrays.decode(arrays.encode(a)), a)
  with pytest.raises(ValueError, match="expected"):
    arrays.decode(arrays.encode(a), shape=(3, 2))
  with pytest.raises(ValueError, match="dtype"):
    arrays.decode({"dtype": "|O", "shape": [1], "data": ""})


def test_inspect(runs, tmp_path, capsys):
  assert inspect_run.main([str(runs / "paired" / "seed_1.mcap"), "--csv", str(tmp_path / "g.csv")]) == 0
  out = capsys.readouterr().out
  assert "status: complete" in out and "env=hopper network=standard strategy=paired" in out and "/generation" in out
  lines = (tmp_path / "g.csv").read_text().splitlines()
  assert lines[0].startswith("generation,steps,") and len(lines) == 4
  data = (runs / "paired" / "seed_1.mcap").read_bytes()
  (tmp_path / "cut.mcap").write_bytes(data[: len(data) // 3])
  assert inspect_run.main([str(tmp_path / "cut.mcap")]) == 0
  assert "status: incomplete after generation" in capsys.readouterr().out
  (tmp_path / "junk.mcap").write_bytes(b"not an mcap")
  assert inspect_run.main([str(tmp_path / "junk.mcap")]) == 2
  assert "is not a readable warpevo run log" in capsys.readouterr().err


def test_inspect_run_dir_lists_the_replications(runs, capsys):
  assert inspect_run.main([str(runs / "paired")]) == 0
  out = capsys.readouterr().out.splitlines()
  assert [line.split()[:3] for line in out[1:3]] == [["1", "finished", "3"], ["2", "finished", "3"]]
  assert out[-1].startswith("all 2: ") and out[-1].endswith("; finished")
  assert inspect_run.main([str(runs / "paired"), "--csv", "-"]) == 2
  assert "--csv needs one seed_<seed>.mcap log" in capsys.readouterr().err


def test_inspect_projects_the_time_to_the_budget():
  """Hand-computed: over the last 4 generations 2000 steps in 10 training seconds (200 steps/s), 4000 steps
  to go → 20 s; a generation limit 2 generations away at 2.5 s per generation is nearer → 5 s."""
  from warpevo.log.reader import RunRecord

  gens = [{"generation": g, "steps": 500 * g, "wall": {"total": 2.5 * g}, "best_post_fitness": 1.0, "returns_by_behaviour": [g, 2.0 * g]} for g in range(1, 7)]
  rec = RunRecord(path="x", run={"seed": 1, "config": {"budget_steps": 7000, "max_generations": None}}, generations=gens)
  assert inspect_run.pace(rec, 4) == (200.0, 2.5)
  assert inspect_run.to_go(rec, 4) == 20.0
  rec.run["config"]["max_generations"] = 8
  assert inspect_run.to_go(rec, 4) == 5.0
  assert "the slowest needs 5 s more" in inspect_run.progress([rec], 4)
  assert inspect_run.status(rec) == "running"
  assert rec.returns_by_behaviour(4) == [4.5, 9.0]  # generations 3–6
  gens[-1]["returns_by_behaviour"] = [6.0, float("nan")]  # no behaviour-2 episode ended well in generation 6
  assert rec.returns_by_behaviour(4) == [4.5, 8.0]
  assert inspect_run.progress([rec], 4).splitlines()[1].split()[7:9] == ["4.5", "8.0"]
  rec.run["config"]["max_generations"] = 6
  assert inspect_run.status(rec) == "at max gen" and inspect_run.to_go(rec, 4) == 0.0
  rec.run["config"]["budget_steps"] = 3000  # both limits passed: the budget is named
  assert inspect_run.status(rec) == "at budget"
  assert inspect_run.progress([rec], 4).splitlines()[1].split()[1:3] == ["at", "budget"]
  assert inspect_run.to_go(RunRecord(path="y", run=rec.run, generations=gens[:1]), 4) is None


def test_inspect_counts_a_stub_at_its_budget_by_its_checkpoint():
  """A stub of a replication already at its budget, resumed beside others (a device segment's second call),
  logs no generation: its checkpoint says where it stands, so the run dir's total keeps its steps (here
  7200 + 3000 = 10200 of 2 × 7000) and it waits at budget with nothing to go."""
  from warpevo.log.reader import RunRecord

  config = {"budget_steps": 7000, "max_generations": None}
  gens = [{"generation": g, "steps": 500 * g, "wall": {"total": 2.5 * g}, "best_post_fitness": 1.0, "returns_by_behaviour": [1.0, 2.0]} for g in range(1, 7)]
  running = RunRecord(path="x", run={"seed": 1, "config": config}, generations=gens)
  stub = RunRecord(
    path="y", run={"seed": 2, "config": config}, checkpoints=[{"generation": 12, "steps": 7200, "wall_time": 40.0, "best": {"best_post": {"fitness": 3.0}}}]
  )
  assert inspect_run.latest(stub) == {"generation": 12, "steps": 7200, "wall": 40.0}
  assert inspect_run.status(stub) == "at budget" and inspect_run.to_go(stub, 4) == 0.0
  lines = inspect_run.progress([running, stub], 4).splitlines()
  assert lines[2].split()[:6] == ["2", "at", "budget", "12", "7200", "102.9%"]
  assert lines[-1] == "all 2: 10200 steps of 14000 (72.9%); at the pace of each one's last 4 generations the slowest needs 20 s more"
  assert inspect_run.latest(RunRecord(path="z", run=stub.run)) == {"generation": 0, "steps": 0, "wall": 0.0}


def test_best_post_fitness_includes_the_post_evaluation_after_the_last_generation():
  """A replication's final post-evaluation runs after its last generation: only its checkpoint and summary
  carry it, and inspect and report show it (here 7 and 9, not the last generation's 5)."""
  from warpevo.log.reader import RunRecord

  run = {
    "seed": 1,
    "config": {"budget_steps": 1000, "max_generations": None, "env": {"name": "hopper"}, "network": {"type": "standard"}, "strategy": {"name": "paired"}},
  }
  gens = [
    {"generation": g, "steps": 50 * g, "wall": {"total": 1.0 * g}, "best_post_fitness": f, "returns_by_behaviour": [1.0, 2.0]} for g, f in ((1, None), (2, 5.0))
  ]
  rec = RunRecord(path="x", run=run, generations=gens[:1])
  assert rec.best_post_fitness is None  # no post-evaluation yet
  rec.generations = gens
  assert rec.best_post_fitness == 5.0
  rec.checkpoints = [{"best": {"best_post": {"fitness": 7.0}}}]
  assert rec.best_post_fitness == 7.0
  assert inspect_run.progress([rec], 2).splitlines()[1].split()[6] == "7.0"
  rec.summary = {"best_post_fitness": 9.0}
  assert rec.best_post_fitness == 9.0
  assert "| hopper | standard | paired | 1 | 9.00 |" in report.markdown({report.condition(rec): [rec]}, [], 2)


def test_statistics_against_scipy():
  a, b = [1137.0, 1250.5, 990.2, 1300.1], [1382.4, 1500.2, 1201.0, 1444.4, 1390.0]
  s = Summary.of(a)
  assert s.mean == pytest.approx(np.mean(a)) and s.sd == pytest.approx(np.std(a, ddof=0)) and s.median == pytest.approx(np.median(a))
  c = compare(a, b)
  ref = sps.mannwhitneyu(a, b, alternative="two-sided")
  assert c.u == ref.statistic and c.p == pytest.approx(ref.pvalue)
  assert c.u == 2.0 and c.effect == pytest.approx(2 * 2 / 20 - 1)  # 1250.5 and 1300.1 beat 1201.0: 2 of 20 pairs


def test_report(runs, capsys):
  assert report.main([str(runs)]) == 0
  text = (runs / "report" / "report.md").read_text()
  assert "| hopper | standard | paired | 2 |" in text and "11, 1382.38, 192.29" in text
  assert "| hopper / standard / paired | hopper / standard / per_behaviour |" in text
  assert "Training return by commanded behaviour: each replication's mean over its last 150 generations." in text
  for png in ("curves.png", "boxplot.png"):
    assert (runs / "report" / png).stat().st_size > 5000
  assert report.main([str(runs / "nowhere")]) == 2


def test_report_best_replays_each_conditions_best_policy(runs, tmp_path):
  """--best: per condition, the replication with the highest best post-evaluation fitness is replayed; on the
  CPU its replayed fitness is the logged one, and the row holds replay's matrix and separation."""
  assert report.main([str(runs), "--out", str(tmp_path), "--best"]) == 0
  text = (tmp_path / "report.md").read_text()
  for strategy in ("paired", "per_behaviour"):
    recs = [read(str(p)) for p in sorted((runs / strategy).glob("seed_*.mcap"))]
    best = max(recs, key=lambda r: r.best_post_fitness)
    res = json.loads((tmp_path / f"best_hopper_standard_{strategy}" / "replay.json").read_text())
    assert res["run"] == best.path
    m = res["behaviour_matrix"]
    row = (
      f"| hopper | standard | {strategy} | {best.path} | {best.best_post_fitness:.2f} | {best.best_post_fitness:.2f} | "
      f"{m[0][0]:.1f}, {m[0][1]:.1f} | {m[1][0]:.1f}, {m[1][1]:.1f} | {res['differentiation']:.1f} | {res['separation_activation']:.3f} |"
    )
    assert row in text
    assert (tmp_path / f"best_hopper_standard_{strategy}" / "behaviour_2.png").stat().st_size > 1000


def test_report_behaviours_classifies_every_replications_best_policy(runs, tmp_path):
  """--behaviours: per condition and command, the replications' majority classes add up to the
  replications, the count performing the command as named is the one a replay of each policy gives, Fisher's
  p compares the two conditions, the replications doing both commands as named are counted, and the scatter and the typical replication's filmstrips are written."""
  from warpevo.tools import behaviours

  assert report.main([str(runs), "--out", str(tmp_path), "--behaviours", "--episodes", "2"]) == 0
  text = (tmp_path / "report.md").read_text()
  groups, _ = report.collect([str(runs)])
  for key, recs in groups.items():
    r = behaviours.replay_condition(recs, 2, "cpu")
    for b in range(2):
      assert sum(sum(c[b].values()) for c in r.counts) == 2 * len(recs)  # every episode in one class
      named = r.classes.commanded[b]
      assert f"| {report.label(key)} | {b + 1} | {named} | {r.performing(b)} of {len(recs)} |" in text
    both = sum(m == list(r.classes.commanded) for m in r.majority)
    assert f"| {report.label(key)} | {both} of {len(recs)} |" in text
  assert "| hopper / standard / paired | hopper / standard / per_behaviour |" in text
  assert (tmp_path / "behaviours.png").stat().st_size > 1000
  assert (tmp_path / "typical_hopper_standard_paired" / "behaviour_1.png").stat().st_size > 1000
  assert report.main([str(runs), "--behaviours", "--episodes", "0"]) == 2


def test_behaviour_tables_count_the_replications_doing_both_commands():
  """Hand-built majorities: of A's 3 replications one does both commands as named (forward, in place), of
  B's two. Fisher's exact p by hand (margins 3 and 3, hypergeometric 1/20, 9/20, 9/20, 1/20): both, 1 of 3
  against 2 of 3, p 1; command 1, 2 of 3 against 2 of 3, p 1; command 2, 2 of 3 against 3 of 3, p 1; and
  3 of 3 against 0 of 3, p 2/20."""
  from warpevo import envs
  from warpevo.config import EnvConfig
  from warpevo.tools import behaviours

  classes = envs.spec(EnvConfig(name="hopper")).classes
  fwd, inp = classes.commanded

  def condition(majority):
    return behaviours.Behaviours("hopper", classes, majority, [], [[{"dx": 0.0, "dy": 0.0, "height_mean": 0.0, "hops": 0.0}] * 2] * 3, 8)

  a = condition([[fwd, inp], [fwd, "backward"], ["falls", inp]])
  b = condition([[fwd, inp], [fwd, inp], ["falls", inp]])
  assert (a.performing_both(), b.performing_both()) == (1, 2)
  lines = behaviours.tables({"A": a, "B": b}, str, [("A", "B")])
  assert "| A | 1 of 3 |" in lines and "| B | 2 of 3 |" in lines
  assert "| first | second | command 1 | command 2 | both |" in lines
  assert "| A | B | 1 | 1 | 1 |" in lines
  a.majority = [[fwd, inp]] * 3
  b.majority = [["falls", "backward"]] * 3
  assert "| A | B | 0.1 | 0.1 | 0.1 |" in behaviours.tables({"A": a, "B": b}, str, [("A", "B")])


def test_report_compares_the_returns_by_behaviour():
  """Hand-computed: behaviour 1 of A (10, 20, 30) beats all of B's (1, 2, 3): U 9 of 9, r +1, exact p 0.1;
  a replication with no behaviour-2 episode in the window (NaN) is left out of behaviour 2 (B: 4, 6)."""
  from warpevo.log.reader import RunRecord

  def rec(b1, b2):
    return RunRecord(path="x", generations=[{"returns_by_behaviour": [b1 + 1.0, b2]}, {"returns_by_behaviour": [b1 - 1.0, b2]}])

  a, b = ("hopper", "gated", "paired", ""), ("hopper", "standard", "paired", "")
  groups = {a: [rec(10, 5.0), rec(20, 7.0), rec(30, 9.0)], b: [rec(1, 4.0), rec(2, float("nan")), rec(3, 6.0)]}
  lines = report.behaviour_tables(groups, [(a, b)], 2)
  assert "| hopper | gated | paired | 3 | 20.0 (10.0–30.0) | 7.0 (5.0–9.0) |" in lines
  assert "| hopper | standard | paired | 3 | 2.0 (1.0–3.0) | 5.0 (4.0–6.0) |" in lines
  assert "| hopper / gated / paired | hopper / standard / paired | 1 | 9.0 | 0.1 | +1.000 |" in lines
  c = sps.mannwhitneyu([5.0, 7.0, 9.0], [4.0, 6.0], alternative="two-sided")
  assert f"| hopper / gated / paired | hopper / standard / paired | 2 | {c.statistic:.1f} | {c.pvalue:.4g} | {2 * c.statistic / 6 - 1:+.3f} |" in lines
  # --below 15: behaviour 1, 1 of A's 3 (10) against all 3 of B's: Fisher's exact p 0.4 (hypergeometric, by hand)
  lines = report.behaviour_tables(groups, [(a, b)], 2, below=(15,))
  assert "| hopper | gated | paired | 3 | 20.0 (10.0–30.0), 1 of 3 | 7.0 (5.0–9.0), 3 of 3 |" in lines
  assert "| hopper | standard | paired | 3 | 2.0 (1.0–3.0), 3 of 3 | 5.0 (4.0–6.0), 2 of 2 |" in lines
  assert "| hopper / gated / paired | hopper / standard / paired | 1 | 9.0 | 0.1 | +1.000 | 0.4 |" in lines
  assert any(
    line.endswith(" | 1 |") and line.startswith("| hopper / gated / paired | hopper / standard / paired | 2 |") for line in lines
  )  # all below in both: p 1
  # two cuts side by side, 15 then 25: behaviour 1, A has 2 of 3 below 25 (10, 20) against B's 3 of 3: Fisher p 1
  lines = report.behaviour_tables(groups, [(a, b)], 2, below=(15, 25))
  assert "| env | network | strategy | n | behaviour 1: median (min–max), below 15, below 25 | behaviour 2: median (min–max), below 15, below 25 |" in lines
  assert "| hopper | gated | paired | 3 | 20.0 (10.0–30.0), 1 of 3, 2 of 3 | 7.0 (5.0–9.0), 3 of 3, 3 of 3 |" in lines
  assert "| first | second | behaviour | U | p | effect r | below 15: Fisher p | below 25: Fisher p |" in lines
  assert "| hopper / gated / paired | hopper / standard / paired | 1 | 9.0 | 0.1 | +1.000 | 0.4 | 1 |" in lines
  groups[b] = [rec(1, float("nan"))]  # no replication of B ran behaviour 2 in the window: no median, no test
  lines = report.behaviour_tables(groups, [(a, b)], 2)
  assert "| hopper | standard | paired | 1 | 1.0 (1.0–1.0) | — |" in lines
  assert "| hopper / gated / paired | hopper / standard / paired | 2 | — | — | — |" in lines


def test_report_splits_a_condition_by_a_setting_that_changes_results():
  """Replications of one env, network and strategy that differ in a setting that changes results (here
  physics.iterations) are two conditions, named by it and compared; seeds and resumable settings (the wall
  limit) do not split them, and a split condition is not matched with the paper's numbers."""
  from warpevo.log.reader import RunRecord

  def rec(seed, iterations, wall, fitness):
    config = {
      "seed": seed,
      "wall_limit": wall,
      "env": {"name": "hopper"},
      "physics": {"iterations": iterations, "substeps": 4},
      "network": {"type": "standard", "split": "paper"},
      "strategy": {"name": "paired"},
    }
    gens = [{"generation": 1, "steps": 100, "best_post_fitness": fitness, "returns_by_behaviour": [fitness, 1.0]}]
    return RunRecord(path=f"s{seed}", run={"seed": seed, "config": config}, generations=gens)

  groups = report.group([rec(1, 10, 60, 5.0), rec(2, 10, 90, 6.0), rec(1, 3, 60, 1.0), rec(2, 3, None, 2.0)])
  a, b = ("hopper", "standard", "paired", "physics.iterations=10"), ("hopper", "standard", "paired", "physics.iterations=3")
  assert list(groups) == [a, b] and [r.path for r in groups[a]] == ["s1", "s2"]
  text = report.markdown(groups, [], 1)
  assert "| hopper | standard | paired (physics.iterations=10) | 2 | 5.50 | 0.50 | 5.50 | 5.00 | 6.00 | — |" in text
  assert "| hopper / standard / paired / physics.iterations=10 | hopper / standard / paired / physics.iterations=3 | 4.0 | " in text
  assert list(report.group([rec(1, 10, 60, 5.0), rec(2, 10, None, 6.0)])) == [("hopper", "standard", "paired", "")]


def test_report_puts_the_studys_ant_fitness_in_metres_beside_it():
  """The study's Ant numbers are a speed per step; with the paper's reward (metres) the paper column adds them
  times the control dt: 373.06 × 4 × 0.004125 = 6.155 (by hand), and the footnote says what «× dt» is. The
  reference code's reward needs neither."""
  from warpevo.log.reader import RunRecord

  def rec(variant):
    config = {
      "env": {"name": "ant", "reward_variant": variant},
      "physics": {"timestep": 0.004125, "substeps": 4},
      "network": {"type": "standard", "split": "paper"},
      "strategy": {"name": "paired"},
    }
    return RunRecord(path="a", run={"seed": 1, "config": config}, generations=[{"steps": 1, "best_post_fitness": 1.0, "returns_by_behaviour": [1.0, 1.0]}])

  paper, code = (report.markdown(report.group([rec(v)]), [], 1) for v in ("paper", "reference_code"))
  assert "| 2, 373.06, — (× dt: 6.16) |" in paper and "«× dt»" in paper
  assert "| 2, 373.06, — |" in code and "«× dt»" not in code


def test_report_at_steps_compares_the_replications_as_they_stood_then(tmp_path):
  """--steps N: each replication's generations past N steps left out, so its best post-evaluation fitness is the
  last logged by then (not its checkpoint's or summary's); one that has not got to N is left out and named."""
  from warpevo.log.reader import RunRecord

  run = {"seed": 1, "config": {"env": {"name": "hopper"}, "network": {"type": "standard"}, "strategy": {"name": "paired"}}}

  def rec(path, points):
    gens = [{"generation": i + 1, "steps": st, "best_post_fitness": f, "returns_by_behaviour": [f, 1.0]} for i, (st, f) in enumerate(points)]
    return RunRecord(path=path, run=run, generations=gens, checkpoints=[{"best": {"best_post": {"fitness": 99.0}}}], summary={"best_post_fitness": 99.0})

  a = rec("a", [(100, 5.0), (200, 8.0), (300, 12.0)])
  assert a.best_post_fitness == 99.0
  cut = a.at_steps(250)
  assert cut is not None and [g["steps"] for g in cut.generations] == [100, 200] and cut.best_post_fitness == 8.0
  assert a.at_steps(301) is None
  text = report.markdown({report.condition(cut): [cut]}, [], 2, steps=250, short=["b"])
  assert "| hopper | standard | paired | 1 | 8.00 |" in text
  assert "As at 250 steps: each replication's generations after its first 250 steps left out." in text and "Not there yet, left out: b" in text


def test_inspect_at_steps_lists_each_replication_as_it_stood_then():
  """--steps N: per replication, the last generation logged by N steps, its best post-evaluation fitness then (not
  the checkpoint's 99) and its returns by behaviour over the window ending there (hand-computed: generations 1–2
  of 3 → means 1.5 and 3.0); one short of N is named with its steps."""
  from warpevo.log.reader import RunRecord

  def rec(seed, n):
    gens = [
      {"generation": g, "steps": 100 * g, "wall": {"total": 1.0 * g}, "best_post_fitness": 10.0 * g, "returns_by_behaviour": [g, 2.0 * g]}
      for g in range(1, n + 1)
    ]
    return RunRecord(path=f"s{seed}", run={"seed": seed}, generations=gens, checkpoints=[{"best": {"best_post": {"fitness": 99.0}}}])

  lines = inspect_run.as_at([rec(1, 3), rec(2, 1)], 5, 250).splitlines()
  assert lines[0] == "As at 250 steps: each replication's generations after its first 250 steps left out."
  assert lines[2].split() == ["1", "2", "200", "20.0", "1.5", "3.0"]
  assert lines[3] == "not there yet: seed 2 (100 steps)" and len(lines) == 4


def test_report_counts_the_incomplete_runs_per_run_dir():
  from warpevo.log.reader import RunRecord

  def rec(path, done):
    return RunRecord(path=path, summary={"best_post_fitness": 1.0} if done else None)

  groups = {
    ("hopper", "standard", "paired"): [rec("a/seed_1.mcap", False), rec("a/seed_2.mcap", False)],
    ("hopper", "gated", "paired"): [rec("b/seed_1.mcap", True), rec("b/seed_3.mcap", False)],
  }
  assert report.incomplete(groups) == "a: all of 2; b: 1 of 2 (seed_3)"


def test_report_curves_stop_where_every_replication_has_data():
  """The mean ± sd band of a condition ends at the steps its shortest run reached (a cut run's survivors
  alone would make another mean)."""
  from types import SimpleNamespace

  def rec(points):
    return SimpleNamespace(generations=[{"steps": s, "best_post_fitness": f} for s, f in points])

  a = rec([(100, 10.0), (200, 20.0), (300, 30.0)])
  b = rec([(100, 30.0), (200, 40.0)])
  grid, mean, sd = report.band([a, b], points=3)
  np.testing.assert_array_equal(grid, [0.0, 100.0, 200.0])
  assert np.isnan(mean[0])  # before any post-evaluation
  np.testing.assert_allclose(mean[1:], [20.0, 30.0])
  np.testing.assert_allclose(sd[1:], [10.0, 10.0])


def test_replay_reproduces_logged_post_evaluation(runs, tmp_path):
  res = replay.replay(str(runs / "paired" / "seed_1.mcap"), str(tmp_path), "cpu", episodes=4, draw=True)
  assert res["post_evaluation_fitness"] == pytest.approx(res["logged_best_post_fitness"], abs=1e-9)
  assert [sum(s["classes"].values()) for s in res["behaviours"]] == [4, 4]  # the post-evaluation's 2 each, and 2 more
  for f in ("behaviour_1.gif", "behaviour_1.png", "behaviour_2.png", "modularity.png"):
    assert (tmp_path / f).stat().st_size > 1000
  assert json.loads((tmp_path / "replay.json").read_text())["differentiation"] == res["differentiation"]
  assert np.asarray(res["behaviour_matrix"]).shape == (2, 2)


def test_replay_of_a_cut_run_uses_its_last_checkpoint(runs, tmp_path):
  """A run cut before its summary (killed, or stopped by wall_limit) replays the best post-evaluated policy
  of its last checkpoint and reproduces that checkpoint's fitness (CPU)."""
  data = (runs / "paired" / "seed_1.mcap").read_bytes()
  cut = tmp_path / "cut.mcap"
  cut.write_bytes(data[: int(len(data) * 0.6)])
  rec = read(str(cut))
  assert rec.summary is None and rec.checkpoints
  res = replay.replay(str(cut), str(tmp_path / "out"), "cpu", episodes=4, draw=False)
  assert res["logged_best_post_fitness"] == rec.checkpoints[-1]["best"]["best_post"]["fitness"]
  assert res["post_evaluation_fitness"] == pytest.approx(res["logged_best_post_fitness"], abs=1e-9)


def test_behaviour_matrix_of_a_hand_built_policy():
  """A policy that earns term 0 when commanded 1 and term 1 when commanded 2 is perfectly differentiated."""
  weights = np.array([[1.0, 0.0], [0.0, 1.0]])
  term_sums = np.array([[10.0, 0.0], [10.0, 0.0], [0.0, 4.0], [0.0, 4.0]])
  m = behaviour_matrix(term_sums, np.array([0, 0, 1, 1]), weights)
  np.testing.assert_array_equal(m, [[10, 0], [0, 4]])
  assert differentiation(m) == pytest.approx(7.0)
  same = behaviour_matrix(np.array([[10.0, 4.0]] * 4), np.array([0, 0, 1, 1]), weights)
  assert differentiation(same) == 0.0
  assert separation(np.array([[1.0, 0.0], [0.0, 2.0]])) == 1.0 and separation(np.array([[1.0, 1.0]])) == 0.0


def test_logs_and_summaries_reach_the_disk_before_they_are_renamed(runs, tmp_path, monkeypatch):
  """A continued log and summary.json are fsynced under their temporary names, then renamed, then their
  directory's entry is fsynced: a crash leaves the old file or the whole new one."""
  import os

  from warpevo import files
  from warpevo.log.writer import continue_log

  events = []
  fsync, replace = os.fsync, os.replace

  def spy_fsync(fd):
    events.append(("fsync", os.readlink(f"/proc/self/fd/{fd}")))
    fsync(fd)

  def spy_replace(a, b):
    events.append(("replace", str(a), str(b)))
    replace(a, b)

  monkeypatch.setattr(os, "fsync", spy_fsync)
  monkeypatch.setattr(os, "replace", spy_replace)
  log, summary = tmp_path / "seed_1.mcap", tmp_path / "summary.json"
  continue_log(str(log), read(str(runs / "paired" / "seed_1.mcap")).messages, 2).close()
  files.write_text(str(summary), "{}")
  for path in (str(log), str(summary)):
    tmp = path + (".resume" if path.endswith(".mcap") else ".tmp")
    renamed = events.index(("replace", tmp, path))
    assert ("fsync", tmp) in events[:renamed] and ("fsync", str(tmp_path)) in events[renamed:]
  assert events[-1] == ("fsync", str(tmp_path)) and summary.read_text() == "{}"
  assert read(str(log)).checkpoints[-1]["generation"] == 2
