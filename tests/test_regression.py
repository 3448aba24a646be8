"""CPU results stay what they were: a short batch of episodes per env against returns recorded before the
GPU optimisations (the one-thread-per-world policy of commit e6d85dc gives the same numbers). An
optimisation that changes a result on the CPU fails here. The horizon is short (15 steps) and the tolerance
1e-4, so CPUs that round differently (FMA) still agree — and so do MuJoCo-Warp 4.0.0 and 4.2.0, and 20 and
40 line-search iterations: the numbers were recorded on the first and hold on the second. Longer episodes
amplify the last digits (the README's quick start, 100-step episodes for 10 generations, moved from 72.1317
on 4.0.0 to 72.9301 on 4.2.0; docs/study.md compares the study's policies under both)."""

import numpy as np
import pytest
from conftest import make_rollout, random_params

GOLDEN = {
  "hopper": ([-6.59147, 18.132538, -3.678718, 14.527689, -4.246761, 10.363612], [5, 4, 4, 4, 4, 15]),
  "ant": ([-0.020209, -0.006936, 0.008827, 0.030078, 0.026002, -0.001347], [15] * 6),
}


@pytest.mark.parametrize("env", ["hopper", "ant"])
def test_cpu_returns_unchanged(env):
  r = make_rollout(env, 6, max_steps=15)
  params = random_params(r.net, 6, seed=11, scale=0.3)
  s = np.arange(6)
  res = r.evaluate(params, s % 2, s + 100, s + 200, action_noise=0.01)
  returns, lengths = GOLDEN[env]
  np.testing.assert_array_equal(res.lengths, lengths)
  np.testing.assert_allclose(res.returns, returns, rtol=1e-4, atol=2e-6)


def test_cpu_graph_replay_equals_eager_launches():
  """The CPU replays Warp's recorded launches (rollout.graph); launching every kernel from Python instead
  gives the same episodes bit for bit, early stop included (worlds end at different steps)."""
  n = 8
  graph = make_rollout("hopper", n, max_steps=60)
  eager = make_rollout("hopper", n, max_steps=60)
  eager.use_graph = False
  assert graph.use_graph
  params = random_params(graph.net, n, seed=3, scale=0.3)
  s = np.arange(n)
  collect = (s % 3 == 0).astype(np.int32)
  a = graph.evaluate(params, s % 2, s, s + 7, collect=collect, action_noise=0.01)
  b = eager.evaluate(params, s % 2, s, s + 7, collect=collect, action_noise=0.01)
  assert len(set(a.lengths.tolist())) > 1
  for field in ("returns", "lengths", "reasons", "term_sums", "obs_sum", "obs_sumsq", "obs_count"):
    np.testing.assert_array_equal(getattr(a, field), getattr(b, field), err_msg=field)
  assert graph.timing.control_steps == eager.timing.control_steps > 0
