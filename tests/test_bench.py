"""tools/bench.py and its cases (tools/benchmarks/): the launch counter counts what was launched, the
throughput, solver and ttf cases run end to end, and --table tabulates saved ttf curves against hand-computed numbers."""

import json

import numpy as np
import pytest
import warp as wp
from conftest import bench_metrics

from tools import bench
from tools.benchmarks import curves, solver, throughput, timing, ttf


@wp.kernel
def _add_one(a: wp.array(dtype=float)):
  a[wp.tid()] += 1.0


def test_counted_launches_counts_nonempty_launches_and_restores_warp():
  a = wp.zeros(3, dtype=float, device="cpu")
  original = wp.launch
  with timing.counted_launches() as n:
    for _ in range(3):
      wp.launch(_add_one, dim=3, inputs=[a], device="cpu")
    wp.launch(_add_one, 0, inputs=[a], device="cpu")  # an empty launch runs nothing and is not counted
  assert n == [3] and wp.launch is original
  assert np.array_equal(a.numpy(), [3.0, 3.0, 3.0])


def test_throughput_case_reports_every_metric(capsys):
  throughput.throughput("hopper", 4, "cpu", steps=2, repeats=1)
  out = bench_metrics(capsys, "throughput.")
  for metric in (
    "ratio",
    "raw_control_steps_per_s",
    "raw_ms_per_control_step",
    "launches_per_control_step",
    "us_per_launch",
    "stage.physics.us_per_world_step",
  ):
    assert float(out[f"throughput.hopper.n4.{metric}"]) > 0, metric
  # As many launches with no work cost a part of the control step, not all of it.
  assert 0 < float(out["throughput.hopper.n4.launch_share"]) < 1
  # Four substeps of MJWarp (dozens of kernels each) plus warpevo's own launches.
  assert float(out["throughput.hopper.n4.launches_per_control_step"]) > 4 * 50


def test_solver_case_caps_the_solver_loop_and_compares_returns(tmp_path, capsys):
  """A tiny trained run under solver caps 10 and 1, then line-search caps 40 (the run's) and 1: the cap bounds
  the iterations run per substep; a single line-search iteration rarely converges, so more episodes hit
  that limit; each baseline reports no comparison, the others a paired comparison of the same episodes."""
  from warpevo.config import Config, EnvConfig, StrategyConfig
  from warpevo.job import run

  cfg = Config(env=EnvConfig(name="hopper", max_steps=25), strategy=StrategyConfig(name="paired"), replications=2, max_generations=2, device="cpu", quiet=True)
  cfg.es.pairs = 2
  run(cfg, str(tmp_path))
  solver.solver(str(tmp_path), [10, 1], episodes=2, device="cpu")
  m = {k: float(v) for k, v in bench_metrics(capsys, "solver.").items()}
  assert m["solver.hopper.it1.solver_loop_iterations_per_substep"] <= 1 < m["solver.hopper.it10.solver_loop_iterations_per_substep"]
  solver.solver(str(tmp_path), [10], episodes=2, device="cpu", ls_iterations=[40, 1])
  m |= {k: float(v) for k, v in bench_metrics(capsys, "solver.").items()}
  assert m["solver.hopper.it10.ls_limit_fraction"] < m["solver.hopper.it10.ls1.ls_limit_fraction"] <= 1
  assert "solver.hopper.it10.wilcoxon_p" not in m
  for case in ("it10", "it1", "it10.ls1"):
    assert np.isfinite(m[f"solver.hopper.{case}.return_behaviour1"]) and m[f"solver.hopper.{case}.failed_episodes"] == 0
    assert case == "it10" or 0 <= m[f"solver.hopper.{case}.wilcoxon_p"] <= 1
    assert m[f"solver.hopper.{case}.launches_per_control_step"] > 0


def test_ttf_case_trains_the_strategy_and_network_it_names(capsys):
  """Zero seconds after the compiling generation: one generation, the case named after the strategy,
  network, stepsize schedule, σ and seed, and a batch as wide as strategy 1's (3 individuals × 2 behaviours + 4
  post-evaluation episodes)."""
  saved: dict = {}
  setting = {"pairs": 1, "lr": 0.01, "strategy": "per_behaviour", "network": "gated", "sigma": 0.05, "seed": 3, "lr_decay": 0.9}
  ttf.time_to_fitness("hopper", [setting], 0.0, "cpu", [1e9], saved)
  case = "ttf.hopper.per_behaviour.gated.pairs1.lr0.01.decay0.9.sigma0.05.seed3"
  out = bench_metrics(capsys, "ttf.")
  assert float(out[f"{case}.generations"]) == 1 and float(out[f"{case}.s_to_1e+09"]) == np.inf
  run = saved[case]
  assert (run["strategy"], run["network"], run["lr_decay"], run["sigma"], run["seed"], run["worlds"]) == ("per_behaviour", "gated", 0.9, 0.05, 3, 10)
  (point,) = run["curve"]
  assert point[1] > 0 and len(point[3]) == 2 and np.all(np.isfinite(point[3]))


def test_ttf_batch_trains_each_seed_as_it_would_alone(capsys):
  """Seeds 1 and 2 side by side in one batch: each its own case and curve, whose generations (steps, best
  post-evaluation fitness, training returns per behaviour) equal those of seed 2 trained alone."""
  saved: dict = {}
  ttf.time_to_fitness("hopper", [{"pairs": 1, "lr": 0.01, "batch": 2}], 2.0, "cpu", [1e9], saved)
  ttf.time_to_fitness("hopper", [{"pairs": 1, "lr": 0.01, "seed": 2}], 2.0, "cpu", [1e9], saved)
  out = bench_metrics(capsys, "ttf.")
  assert {"ttf.hopper.pairs1.lr0.01.batch2.generations", "ttf.hopper.pairs1.lr0.01.batch2.seed2.generations"} <= set(out)
  pair, alone = saved["ttf.hopper.pairs1.lr0.01.batch2.seed2"], saved["ttf.hopper.pairs1.lr0.01.seed2"]
  assert (pair["batch"], pair["seed"], alone["batch"], saved["ttf.hopper.pairs1.lr0.01.batch2"]["seed"]) == (2, 2, 1, 1)
  assert pair["worlds"] == 2 * alone["worlds"]
  n = min(len(pair["curve"]), len(alone["curve"]))
  assert n >= 2
  assert [p[1:] for p in pair["curve"][:n]] == [p[1:] for p in alone["curve"][:n]]
  assert [p[1:] for p in saved["ttf.hopper.pairs1.lr0.01.batch2"]["curve"][:n]] != [p[1:] for p in alone["curve"][:n]]  # seeds differ


def test_ttf_settings_trained_together_each_train_as_alone(capsys):
  """OpenAI-ES and SNES side by side in one batch: each its own case, named after its ES, with SNES's own η_μ
  (conf/es/snes.yaml) kept over the options' lr, and the SNES replication's generations equal to SNES
  trained alone."""
  settings = ttf.ttf_settings([("openai", 0.01), ("snes", 0.01), ("snes", 0.5)], ("es", "lr"))
  assert settings == [{"es": "openai", "lr": 0.01}, {"es": "snes", "lr": 1.0}]
  settings = [{**s, "pairs": 1} for s in settings]
  joined: dict = {}
  ttf.time_to_fitness("hopper", settings, 2.0, "cpu", [1e9], joined)
  alone: dict = {}
  ttf.time_to_fitness("hopper", settings[1:], 2.0, "cpu", [1e9], alone)
  assert {"ttf.hopper.pairs1.lr0.01.generations", "ttf.hopper.snes.pairs1.lr1.generations"} <= set(bench_metrics(capsys, "ttf."))
  openai, snes, snes_alone = joined["ttf.hopper.pairs1.lr0.01"], joined["ttf.hopper.snes.pairs1.lr1"], alone["ttf.hopper.snes.pairs1.lr1"]
  assert (openai["es"], snes["es"], snes["lr"], snes["worlds"]) == ("openai", "snes", 1.0, 2 * snes_alone["worlds"])
  assert curves.setting_label(snes) == "snes, 1 pairs, lr 1, σ 0.02"
  n = min(len(snes["curve"]), len(snes_alone["curve"]))
  assert n >= 2
  assert [p[1:] for p in snes["curve"][:n]] == [p[1:] for p in snes_alone["curve"][:n]]
  assert [p[1:] for p in openai["curve"][:n]] != [p[1:] for p in snes["curve"][:n]]  # the same seed, another ES


def test_leaves_fall_is_the_first_generation_from_which_behaviour_2_stays_above_it():
  def curve(b2):
    return [(0.0, 0, None, [0.0, r]) for r in b2]

  assert curves.leaves_fall(curve([50, 80, 60, 75, 90]), 70) == 4
  assert curves.leaves_fall(curve([80, 90]), 70) == 1
  assert curves.leaves_fall(curve([80, 70]), 70) is None  # at the mark is still fallen


def _curves_file(path, runs: dict) -> str:
  """A curves file as --curves writes it: runs by name, each curve (seconds, steps, best or None, returns)."""
  path.write_text(json.dumps({"env": "hopper", "device": "CPU", "levels": [1137.19], "runs": runs}))
  return str(path)


def _run(best: list, sigma: float, seed: int, b2: list | None = None) -> dict:
  b2 = b2 or [100.0] * len(best)
  return {
    "pairs": 4,
    "lr": 0.1,
    "sigma": sigma,
    "seed": seed,
    "worlds": 9,
    "curve": [[g, g, v, [0.0, r]] for g, (v, r) in enumerate(zip(best, b2, strict=True))],
  }


def test_ttf_setting_names_what_differs_from_the_defaults():
  """A curve's setting names a stepsize schedule beside lr; curves saved before a key existed (no
  lr_decay, no rank_within) read as its default."""
  assert curves.setting_label(_run([None], 0.02, 1)) == "4 pairs, lr 0.1, σ 0.02"
  assert curves.setting_label({**_run([None], 0.1, 1), "lr_decay": 0.99}) == "4 pairs, lr 0.1·0.99^(t−1), σ 0.1"
  assert curves.setting_label({**_run([None], 0.1, 1), "rank_within": "behaviour"}) == "ranks within behaviour, 4 pairs, lr 0.1, σ 0.1"


def test_ttf_table_tabulates_each_seed_and_compares_settings(tmp_path, capsys):
  """Three seeds at σ 0.02 (one file) and three at σ 0.1 (another, one seed ending early): the fitness at a
  generation and at the end with the mean (population sd), "–" at generation 1 (no post-evaluation yet, so
  no mean and no U), behaviour 2's way out of the fall, and the exact Mann–Whitney U of σ 0.02 against
  σ 0.1 (every σ 0.1 seed higher: U 0, p 2/20, effect −1)."""
  low = {f"a{s}": _run([None, v, v + 1], 0.02, s, b2) for s, v, b2 in ((1, 10, [50, 80, 90]), (2, 20, [80, 60, 50]), (3, 30, None))}
  high = {f"b{s}": _run([None, v, v + 1][:n], 0.1, s) for s, v, n in ((1, 40, 3), (2, 50, 3), (3, 60, 2))}
  files = [_curves_file(tmp_path / "low.json", low), _curves_file(tmp_path / "high.json", high)]
  lines = curves.ttf_table(files, [1, 2, 3], 70).splitlines()
  assert lines[0] == "| setting | seed 1 | seed 2 | seed 3 | mean (sd) |"
  a, b = "hopper, CPU: 4 pairs, lr 0.1, σ 0.02", "hopper, CPU: 4 pairs, lr 0.1, σ 0.1"
  assert f"| {a}: best post-evaluation at generation 1 | – | – | – |  |" in lines
  assert f"| {a}: best post-evaluation at generation 2 | 10 | 20 | 30 | 20 (8) |" in lines
  assert f"| {a}: at the end (generation) | 11 (3) | 21 (3) | 31 (3) | 21 (8) |" in lines
  assert f"| {a}: behaviour 2 leaves the fall (70) at generation | 2 | never | 1 |  |" in lines
  assert f"| {b}: best post-evaluation at generation 3 | 41 | 51 | – | 46 (5) |" in lines
  assert f"| {b}: at the end (generation) | 41 (3) | 51 (3) | 60 (2) | 51 (8) |" in lines
  assert not any("at generation 1 (" in line for line in lines)
  assert f"- {a} against {b}, at generation 2 (3 and 3 seeds): U 0, p 0.1, effect -1.00" in lines
  assert f"- {a} against {b}, at generation 3 (3 and 2 seeds): U 0, p 0.2, effect -1.00" in lines
  assert f"- {a} against {b}, at the end (3 and 3 seeds): U 0, p 0.1, effect -1.00" in lines


def test_plot_colours_each_setting_once_with_its_seeds(tmp_path):
  """Two seeds at σ 0.02 and one at σ 0.1 in one file: the legend names each setting once, as --table does,
  with its worlds and seed count, and the PNG is written."""
  runs = {"a1": _run([None, 10], 0.02, 1), "a2": _run([None, 20], 0.02, 2), "b1": {**_run([None, 30], 0.1, 1), "worlds": 17}}
  png = tmp_path / "ttf.png"
  labels = curves.plot_curves(_curves_file(tmp_path / "c.json", runs), str(png))
  assert labels == ["4 pairs, lr 0.1, σ 0.02 (9 worlds, 2 seeds)", "4 pairs, lr 0.1, σ 0.1 (17 worlds, 1 seed)"]
  assert png.stat().st_size > 0


def test_table_refuses_bad_curves_files_in_one_line(tmp_path, monkeypatch, capsys):
  """A missing file, a file that is not a curves file, the same seed of a setting twice, --at 0, values that
  the training config refuses or that cannot count, and a --seed list that --batch overlaps each end the
  tool with exit code 2 and one line naming the bad value, before any case runs."""
  one = _curves_file(tmp_path / "one.json", {"a": _run([None, 1.0], 0.02, 1)})
  (tmp_path / "junk.json").write_text("[1, 2]")
  cases = [
    (["--table", str(tmp_path / "none.json")], f"--table {tmp_path / 'none.json'}: No such file or directory"),
    (["--table", str(tmp_path / "junk.json")], f"--table {tmp_path / 'junk.json'}: not a ttf curves file (as --curves writes them): TypeError("),
    (["--table", one, one], f"--table {one}: hopper, CPU: 4 pairs, lr 0.1, σ 0.02, seed 1 is in more than one curve; give each seed once"),
    (["--table", one, "--at", "0"], "--at 0: must be ≥ 1"),
    (["--case", "ttf", "--sigma", "0.1", "0"], "es.sigma=0.0 must be > 0 (bench.py's --sigma)"),
    (["--case", "ttf", "--lr-decay", "1.5"], "es.lr_decay=1.5 must be in (0, 1] (bench.py's --lr-decay)"),
    (["--case", "study", "--check-every", "0"], "rollout.check_every=0 must be > 0 (bench.py's --check-every)"),
    (["--seconds", "-1"], "--seconds -1: must be ≥ 0"),
    (["--case", "ttf", "--seed", "1", "2", "--batch", "2"], "--seed 1 2 with --batch 2 trains seed 2 twice; give seeds at least --batch apart"),
  ]
  for argv, error in cases:
    monkeypatch.setattr("sys.argv", ["bench.py", *argv])
    with pytest.raises(SystemExit) as e:
      bench.main()
    last = capsys.readouterr().err.strip().splitlines()[-1]
    assert e.value.code == 2 and last.startswith(f"bench.py: error: {error}"), last
