"""The policy kernel against the numpy reference (both networks, both splits), normalisation, clipping,
action noise, and the parameter layout and genome converter."""

import numpy as np
import pytest
import warp as wp
from conftest import make_rollout

from warpevo.config import NetworkConfig
from warpevo.network import NetworkSpec

N = 64


def run_policy(r, params, obs, mean, std, noise=0.0, noise_seed=None, length=0):
  r.arrays.params.assign(np.ascontiguousarray(params.T, dtype=np.float32))
  r.arrays.obs.assign(obs.astype(np.float32))
  r.arrays.norm_mean.assign(mean[None].astype(np.float32))
  r.arrays.norm_std.assign(std[None].astype(np.float32))
  r.arrays.world_group.zero_()
  r.arrays.collect.zero_()
  r.arrays.done.zero_()
  r.arrays.lengths.fill_(length)
  r.arrays.noise_seed.assign(np.arange(r.nworld, dtype=np.int32) if noise_seed is None else noise_seed)
  r.step.noise_std = noise
  with wp.ScopedDevice(r.device):
    r.step.policy()
  return r.d.ctrl.numpy().astype(np.float64), r.arrays.hidden.numpy().T.astype(np.float64)


@pytest.fixture(scope="module", params=[("standard", "paper"), ("gated", "paper"), ("gated", "reference_code")], ids=lambda p: "-".join(p))
def case(request):
  kind, split = request.param
  r = make_rollout("hopper", N, network=NetworkConfig(type=kind, split=split, hidden=50))
  rng = np.random.default_rng(1)
  params = rng.standard_normal((N, r.net.nparam)) * 0.3
  obs = rng.standard_normal((N, 17)) * 3.0
  obs[:4, :] = 80.0  # normalised far beyond ±5: clipped
  mean = rng.standard_normal(17) * 0.5
  std = rng.uniform(0.5, 2.0, 17)
  r.split = split if kind == "gated" else None
  return r, params, obs, mean, std


def test_forward_matches_numpy(case):
  r, params, obs, mean, std = case
  ctrl, hidden = run_policy(r, params, obs, mean, std)
  expected = np.stack([r.net.forward(params[w], obs[w], mean, std) for w in range(N)])
  np.testing.assert_allclose(ctrl, expected, atol=2e-5)
  x = np.clip((obs - mean) / std, -5, 5)
  np.testing.assert_allclose(hidden, np.stack([r.net.hidden(params[w], x[w]) for w in range(N)]), atol=2e-5)
  assert np.any(np.abs(ctrl) == 1.0) and np.any(np.abs(ctrl) < 0.99)  # both clipped and free outputs


def test_gated_units_silent(case):
  r, params, obs, mean, std = case
  _, hidden = run_policy(r, params, obs, mean, std)
  k = r.net.ngated
  if k == 0:
    assert np.all(np.abs(hidden) > 0)
    return
  assert k == {"paper": 25, "reference_code": 16}[r.split]
  assert np.all(hidden[:, k:] == 0.0)  # units past the gated ones never reach the motors
  assert np.all(np.abs(hidden[:, :k]) < 1.0)


def test_action_noise_is_gaussian_and_deterministic(case):
  r, params, obs, mean, std = case
  params = params * 0.01  # unsaturated outputs
  clean, _ = run_policy(r, params, obs, mean, std)
  noisy, _ = run_policy(r, params, obs, mean, std, noise=0.01)
  again, _ = run_policy(r, params, obs, mean, std, noise=0.01)
  later, _ = run_policy(r, params, obs, mean, std, noise=0.01, length=7)
  diff = (noisy - clean).ravel()
  assert 0.007 < diff.std() < 0.013 and abs(diff.mean()) < 0.003
  np.testing.assert_array_equal(noisy, again)  # same (seed, step): same noise
  assert not np.allclose(noisy, later)  # another step: other noise


def test_parameter_counts():
  assert NetworkSpec.build(NetworkConfig(hidden=50), 17, 3).nparam == 1053
  assert NetworkSpec.build(NetworkConfig(hidden=100), 30, 8).nparam == 3908
  assert NetworkSpec.build(NetworkConfig(type="gated", split="reference_code", hidden=100), 30, 8).ngated == 35


def test_original_genome_layout():
  net = NetworkSpec.build(NetworkConfig(hidden=3), 2, 1)
  # evonet: [b1 (3), b2 (1), W1 rows (3×2), W2 rows (1×3)]
  genome = np.array([1, 2, 3, 4, 10, 11, 20, 21, 30, 31, 40, 41, 42], float)
  w1, b1, w2, b2 = net.unpack(net.from_original(genome))
  np.testing.assert_array_equal(b1, [1, 2, 3])
  np.testing.assert_array_equal(b2, [4])
  np.testing.assert_array_equal(w1, [[10, 11], [20, 21], [30, 31]])
  np.testing.assert_array_equal(w2, [[40, 41, 42]])
  np.testing.assert_array_equal(net.to_original(net.from_original(genome)), genome)
  with pytest.raises(ValueError, match="13"):
    net.from_original(genome[:-1])


def test_init_row_norms():
  net = NetworkSpec.build(NetworkConfig(hidden=50), 17, 3)
  w1, b1, w2, b2 = net.unpack(net.init(np.random.default_rng(0)))
  np.testing.assert_allclose(np.linalg.norm(w1, axis=1), 1.0)
  np.testing.assert_allclose(np.linalg.norm(w2, axis=1), 0.01)
  assert not b1.any() and not b2.any()
