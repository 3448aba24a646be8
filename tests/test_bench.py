"""tools/bench.py: the launch counter counts what was launched, and the throughput, solver and ttf cases run end to end."""

import numpy as np
import warp as wp

from warpevo.tools import bench


def _metrics(capsys, case: str) -> dict[str, str]:
  """The `case.metric value` lines printed so far whose name starts with case, by name."""
  return dict(line.rsplit(" ", 1) for line in capsys.readouterr().out.splitlines() if line.startswith(case))


@wp.kernel
def _add_one(a: wp.array(dtype=float)):
  a[wp.tid()] += 1.0


def test_counted_launches_counts_nonempty_launches_and_restores_warp():
  a = wp.zeros(3, dtype=float, device="cpu")
  original = wp.launch
  with bench.counted_launches() as n:
    for _ in range(3):
      wp.launch(_add_one, dim=3, inputs=[a], device="cpu")
    wp.launch(_add_one, 0, inputs=[a], device="cpu")  # an empty launch runs nothing and is not counted
  assert n == [3] and wp.launch is original
  assert np.array_equal(a.numpy(), [3.0, 3.0, 3.0])


def test_throughput_case_reports_every_metric(capsys):
  bench.throughput("hopper", 4, "cpu", steps=2, repeats=1)
  out = _metrics(capsys, "throughput.")
  for metric in ("ratio", "raw_control_steps_per_s", "launches_per_control_step", "us_per_launch", "stage.physics.us_per_world_step"):
    assert float(out[f"throughput.hopper.n4.{metric}"]) > 0, metric
  # Four substeps of MJWarp (dozens of kernels each) plus warpevo's own launches.
  assert float(out["throughput.hopper.n4.launches_per_control_step"]) > 4 * 50


def test_solver_case_caps_the_solver_loop_and_compares_returns(tmp_path, capsys):
  """A tiny trained run under caps 10 and 1: the cap bounds the iterations run per substep and cuts launches;
  the baseline cap reports no comparison, the other one a paired comparison of the same episodes."""
  from warpevo.config import Config, EnvConfig, StrategyConfig
  from warpevo.train import run

  cfg = Config(env=EnvConfig(name="hopper", max_steps=25), strategy=StrategyConfig(name="paired"), replications=2, max_generations=2, device="cpu", quiet=True)
  cfg.es.pairs = 2
  run(cfg, str(tmp_path))
  bench.solver(str(tmp_path), [10, 1], episodes=2, device="cpu")
  out = _metrics(capsys, "solver.")
  m = {k: float(v) for k, v in out.items()}
  assert m["solver.hopper.it1.solver_loop_iterations_per_substep"] <= 1 < m["solver.hopper.it10.solver_loop_iterations_per_substep"]
  assert m["solver.hopper.it1.launches_per_control_step"] < m["solver.hopper.it10.launches_per_control_step"]
  assert "solver.hopper.it10.wilcoxon_p" not in m and 0 <= m["solver.hopper.it1.wilcoxon_p"] <= 1
  for cap in (10, 1):
    assert np.isfinite(m[f"solver.hopper.it{cap}.return_behaviour1"]) and m[f"solver.hopper.it{cap}.failed_episodes"] == 0


def test_ttf_case_trains_the_strategy_and_network_it_names(capsys):
  """Zero seconds after the compiling generation: one generation, the case named after the strategy,
  network, σ and seed, and a batch as wide as strategy 1's (3 individuals × 2 behaviours + 4 post-evaluation episodes)."""
  curves: dict = {}
  bench.time_to_fitness("hopper", 1, 0.01, 0.0, "cpu", [1e9], curves, strategy="per_behaviour", network="gated", sigma=0.05, seed=3)
  case = "ttf.hopper.per_behaviour.gated.pairs1.lr0.01.sigma0.05.seed3"
  out = _metrics(capsys, "ttf.")
  assert float(out[f"{case}.generations"]) == 1 and float(out[f"{case}.s_to_1e+09"]) == np.inf
  run = curves[case]
  assert (run["strategy"], run["network"], run["sigma"], run["seed"], run["worlds"]) == ("per_behaviour", "gated", 0.05, 3, 10)
  (point,) = run["curve"]
  assert point[1] > 0 and len(point[3]) == 2 and np.all(np.isfinite(point[3]))


def test_ttf_batch_trains_each_seed_as_it_would_alone(capsys):
  """Seeds 1 and 2 side by side in one batch: each its own case and curve, whose generations (steps, best
  post-evaluation fitness, training returns per behaviour) equal those of seed 2 trained alone."""
  curves: dict = {}
  bench.time_to_fitness("hopper", 1, 0.01, 2.0, "cpu", [1e9], curves, batch=2)
  bench.time_to_fitness("hopper", 1, 0.01, 2.0, "cpu", [1e9], curves, seed=2)
  out = _metrics(capsys, "ttf.")
  assert {"ttf.hopper.pairs1.lr0.01.batch2.generations", "ttf.hopper.pairs1.lr0.01.batch2.seed2.generations"} <= set(out)
  pair, alone = curves["ttf.hopper.pairs1.lr0.01.batch2.seed2"], curves["ttf.hopper.pairs1.lr0.01.seed2"]
  assert (pair["batch"], pair["seed"], alone["batch"], curves["ttf.hopper.pairs1.lr0.01.batch2"]["seed"]) == (2, 2, 1, 1)
  assert pair["worlds"] == 2 * alone["worlds"]
  n = min(len(pair["curve"]), len(alone["curve"]))
  assert n >= 2
  assert [p[1:] for p in pair["curve"][:n]] == [p[1:] for p in alone["curve"][:n]]
  assert [p[1:] for p in curves["ttf.hopper.pairs1.lr0.01.batch2"]["curve"][:n]] != [p[1:] for p in alone["curve"][:n]]  # seeds differ
