"""CUDA: the captured-graph rollout agrees with eager launches, replays deterministically, and training
runs end to end. Marked ``gpu``: skipped without a CUDA device."""

import numpy as np
import pytest
from conftest import bench_metrics, make_rollout, one_done_at_resume, random_params

from tools.benchmarks import throughput
from warpevo.config import Config, EnvConfig, StrategyConfig
from warpevo.trainer import Runner, Trainer

pytestmark = pytest.mark.gpu


@pytest.mark.parametrize("env", ["hopper", "ant"])
def test_cuda_graph_matches_eager_launches(env):
  """The captured graph runs the same launches as the eager loop (a GPU install may lack Warp's CPU backend,
  so the CPU comparison is the physics tests' job), so they agree as repeats of one rollout do (next test):
  repeats differ by MJWarp's atomic sums, hence the 5e-3 tolerance rather than a bit-exact one."""
  n = 64
  graph = make_rollout(env, n, max_steps=60, device="cuda:0")
  eager = make_rollout(env, n, max_steps=60, device="cuda:0")
  eager.use_graph = False
  assert graph.use_graph
  params = random_params(graph.net, n, scale=0.2)
  seeds = np.arange(n)
  a = graph.evaluate(params, seeds % 2, seeds, seeds + 7, action_noise=0.01)
  b = eager.evaluate(params, seeds % 2, seeds, seeds + 7, action_noise=0.01)
  np.testing.assert_array_equal(a.lengths, b.lengths)
  np.testing.assert_allclose(a.returns, b.returns, rtol=5e-3, atol=0.5)
  np.testing.assert_allclose(a.term_sums, b.term_sums, rtol=5e-3, atol=0.5)
  assert not a.failed.any()


def test_cuda_graph_replays_and_stops_early():
  """Repeats of the same episodes on the GPU are not bit-identical (MJWarp orders contacts and sums with
  atomics; its DeterminismType.ALL did not change that in mujoco-warp 4.0.0, BENCHMARKS.md "GPU repeatability"):
  returns agree to 0.5%."""
  n = 256
  r = make_rollout("hopper", n, max_steps=500, device="cuda:0")
  params = np.zeros((n, r.net.nparam))  # every Hopper falls within ~60 steps
  seeds = np.arange(n)
  a = r.evaluate(params, seeds % 2, seeds, seeds, action_noise=0.01)
  b = r.evaluate(params, seeds % 2, seeds, seeds, action_noise=0.01)
  assert a.lengths.max() < 200 and np.all(a.reasons == 1)
  np.testing.assert_array_equal(a.lengths, b.lengths)
  np.testing.assert_allclose(a.returns, b.returns, rtol=5e-3, atol=0.5)


def test_training_on_cuda():
  cfg = Config(env=EnvConfig(name="hopper", max_steps=100), strategy=StrategyConfig(name="paired"), replications=3, max_generations=3, device="cuda:0")
  t = Trainer(cfg, "cuda:0")
  t.run()
  for rep in t.reps:
    assert rep.state.generation == 3 and rep.state.steps > 0 and np.isfinite(rep.state.best_post.fitness)


def test_overlap_on_cuda():
  """rollout.overlap (null: on for CUDA): the next control steps run on the GPU while the host takes the ES
  steps; every replication finishes its generations with finite results."""
  cfg = Config(env=EnvConfig(name="hopper", max_steps=100), strategy=StrategyConfig(name="paired"), replications=3, max_generations=3, device="cuda:0")
  t = Trainer(cfg, "cuda:0")
  assert t.overlap
  t.run()
  for rep in t.reps:
    assert rep.state.generation == 3 and rep.state.steps > 0 and np.isfinite(rep.state.best_post.fitness)


def test_streams_on_cuda():
  """rollout.streams=2: two trainers on their own CUDA streams, run in turn, finish every replication; the
  results read on a rollout's stream (pinned buffers) equal Warp's own synchronous copies."""
  cfg = Config(env=EnvConfig(name="hopper", max_steps=100), strategy=StrategyConfig(name="paired"), replications=3, max_generations=3, device="cuda:0")
  cfg.rollout.streams = 2
  r = Runner(cfg, "cuda:0")
  assert len({id(t.rollout.stream) for t in r.trainers}) == 2
  while r.running:
    r.step()
  for rep in r.reps:
    assert rep.state.generation == 3 and rep.state.steps > 0 and np.isfinite(rep.state.best_post.fitness)
  roll = r.trainers[1].rollout
  np.testing.assert_array_equal(roll.results().lengths, roll.arrays.lengths.numpy())
  np.testing.assert_array_equal(roll.results().returns, roll.arrays.returns.numpy().astype(np.float64))


def test_narrow_slot_on_cuda():
  """A replication already at its limit when the batch is built gets a narrow slot (its two best-policy
  episodes, not a generation's worlds) inside the captured graph; the others train to their limit beside
  it, it trains nothing more, and every replication's best policy's episodes come out."""
  cfg = Config(env=EnvConfig(name="hopper", max_steps=60), strategy=StrategyConfig(name="paired"), replications=3, max_generations=4, device="cuda:0", seed=5)
  cfg.es.pairs = 3
  t, done = one_done_at_resume(cfg, "cuda:0")  # seed 6 already at generation 4
  full = done.slots[0].hi - done.slots[0].lo
  assert t.rollout.nworld == 2 * full + 2 and [s.hi - s.lo for s in t.slots] == [full, 2, full] and t.rollout.use_graph
  steps6 = t.reps[1].state.steps
  t.run()
  assert [r.state.generation for r in t.reps] == [4, 4, 4] and t.reps[1].state.steps == steps6
  np.testing.assert_array_equal(t.reps[1].state.es.theta, done.reps[1].state.es.theta)
  assert all(np.isfinite(r.state.best_post.fitness) for r in t.reps)
  assert sorted(t.best_episodes()) == [5, 6, 7] and [e["behaviour"] for e in t.best_episodes()[6]] == [0, 1]


def test_throughput_case_splits_the_control_step_into_launches_and_work(capsys):
  """On CUDA, as on the CPU (test_bench), the control step's launches with no work cost part of it."""
  throughput.throughput("hopper", 8, "cuda:0", steps=2, repeats=1)
  out = bench_metrics(capsys, "throughput.")
  assert 0 < float(out["throughput.hopper.n8.launch_share"]) < 1
  assert float(out["throughput.hopper.n8.noop_ms_per_control_step"]) > 0
