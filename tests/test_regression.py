"""CPU results stay what they were: a short batch of episodes per env against returns recorded before the
GPU optimisations (the one-thread-per-world policy of commit e6d85dc gives the same numbers; the README's
quick start, 72.1317…, too). An optimisation that changes a result on the CPU fails here. The horizon is
short (15 steps) and the tolerance 1e-4, so CPUs that round differently (FMA) still agree."""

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
