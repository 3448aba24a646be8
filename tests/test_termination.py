"""Termination, freezing, parking, non-finite handling and determinism of whole episodes."""

import dataclasses

import numpy as np
import warp as wp
from conftest import make_rollout, random_params

from warpevo import envs
from warpevo.config import EnvConfig
from warpevo.rollout import REASONS, Trajectory


def evaluate(r, params, seeds, behaviour=None, **kw):
  n = r.nworld
  return r.evaluate(params, np.zeros(n, int) if behaviour is None else behaviour, seeds, seeds + 1000, action_noise=0.01, **kw)


def test_zero_action_hopper_falls_and_ant_stands():
  h = make_rollout("hopper", 4, max_steps=200)
  res = evaluate(h, np.zeros((4, h.net.nparam)), np.arange(4))
  assert np.all(res.reasons == REASONS.index("fell"))
  assert np.all((res.lengths > 5) & (res.lengths < 200))
  a = make_rollout("ant", 4, max_steps=60)
  res = evaluate(a, np.zeros((4, a.net.nparam)), np.arange(4))
  assert np.all(res.reasons == REASONS.index("timeout"))  # a held (zero-torque) Ant rests on its legs
  np.testing.assert_array_equal(res.lengths, 60)


def test_finished_world_freezes_and_is_parked():
  r = make_rollout("hopper", 4, max_steps=200)
  params = np.zeros((4, r.net.nparam))
  res = evaluate(r, params, np.arange(4))
  stop = int(res.lengths.min())
  # Step the same episodes by hand: after a world terminates its return and length must not change.
  with wp.ScopedDevice("cpu"):
    r.step.reset()
    seen = []
    for _ in range(int(res.lengths.max()) + 5):
      r.step.run()
      seen.append((r.arrays.returns.numpy().copy(), r.arrays.lengths.numpy().copy(), r.arrays.done.numpy().copy()))
  w = int(np.argmin(res.lengths))
  ret_at_end = seen[stop - 1][0][w]
  for ret, length, done in seen[stop - 1 :]:
    assert done[w] == 1 and ret[w] == ret_at_end and length[w] == stop
  assert r.d.qpos.numpy()[w, 1] > 1000.0  # parked far above the floor: no contacts
  np.testing.assert_array_equal(seen[-1][0], res.returns)  # by hand == evaluate(), every world frozen


def test_nonfinite_parameters_end_only_that_world():
  r = make_rollout("hopper", 4, max_steps=40)
  params = random_params(r.net, 4)
  clean = evaluate(r, params, np.arange(4))
  params[2, :] = np.nan
  res = evaluate(r, params, np.arange(4))
  assert res.reasons[2] == REASONS.index("nonfinite") and res.lengths[2] == 1
  assert res.failed[2] and not res.failed[[0, 1, 3]].any()
  keep = [0, 1, 3]
  np.testing.assert_array_equal(res.returns[keep], clean.returns[keep])
  np.testing.assert_array_equal(res.lengths[keep], clean.lengths[keep])


def test_overflow_ends_episode():
  r = make_rollout("hopper", 4, max_steps=40)
  tiny = type(r)(r.env, r.env_cfg, __import__("warpevo.config", fromlist=["PhysicsConfig"]).PhysicsConfig(), r.net, 4, "cpu", r.rollout_cfg, nconmax=1)
  res = evaluate(tiny, np.zeros((4, r.net.nparam)), np.arange(4))
  assert np.all(res.reasons == REASONS.index("overflow")) and np.all(res.overflow != 0)
  assert res.failed.all()


def test_determinism_and_seed_sensitivity():
  r = make_rollout("hopper", 4, max_steps=40)
  params = random_params(r.net, 4, seed=5)
  a = evaluate(r, params, np.arange(4))
  b = evaluate(r, params, np.arange(4))
  c = evaluate(r, params, np.arange(4) + 10)
  np.testing.assert_array_equal(a.returns, b.returns)
  np.testing.assert_array_equal(a.term_sums, b.term_sums)
  assert np.all(a.returns != c.returns)


def test_inactive_worlds_cost_nothing_and_change_nothing():
  r = make_rollout("hopper", 4, max_steps=40)
  params = random_params(r.net, 4)
  full = evaluate(r, params, np.arange(4))
  masked = evaluate(r, params, np.arange(4), active=np.array([1, 0, 1, 0]))
  np.testing.assert_array_equal(masked.returns[[0, 2]], full.returns[[0, 2]])
  assert masked.lengths[1] == 0 and masked.returns[1] == 0


def test_obs_statistics_sum_what_the_policy_saw():
  r = make_rollout("hopper", 4, max_steps=30)
  params = random_params(r.net, 4)
  res = evaluate(r, params, np.arange(4), collect=np.array([1, 0, 1, 0]))
  np.testing.assert_array_equal(res.obs_count, res.lengths * np.array([1, 0, 1, 0]))
  assert res.obs_sum[1].sum() == 0 and res.obs_sumsq[0].sum() > 0
  # Behaviour inputs are constant: their sums are count · value.
  np.testing.assert_allclose(res.obs_sum[0, -2], 5.0 * res.obs_count[0])


def test_recorded_trajectory_is_the_episode():
  from warpevo.rollout import Trajectory

  r = make_rollout("hopper", 4, max_steps=60)
  params = random_params(r.net, 4)
  plain = evaluate(r, params, np.arange(4))
  traj = Trajectory()
  rec = evaluate(r, params, np.arange(4), trajectory=traj)
  np.testing.assert_array_equal(rec.returns, plain.returns)
  for w in range(4):
    t = traj.world(w)
    assert len(t["obs"]) == len(t["qpos"]) == len(t["ctrl"]) == plain.lengths[w]
    assert t["qpos"][:, 1].max() < 1.0  # never the parked pose


def test_a_fatal_contact_ends_the_episode_when_observed():
  """A Hopper whose foot is fatal ends as fallen on the step whose observation first shows the foot down
  (termination reads the contacts the observation does): every observation it acted on shows it up, and
  the same episodes with the foot not fatal touch down there."""
  robot = dataclasses.replace(envs.robot_of(EnvConfig(name="hopper")), fatal_contacts=["foot_geom"])
  fatal = make_rollout("hopper", 4, max_steps=100, robot=robot)
  plain = make_rollout("hopper", 4, max_steps=100)
  params, seeds, foot = random_params(plain.net, 4), np.arange(4), 8 + 2 * 3  # the foot's observation
  ends, long = Trajectory(), Trajectory()
  res = evaluate(fatal, params, seeds, trajectory=ends)
  ref = evaluate(plain, params, seeds, trajectory=long)
  assert np.all(res.reasons == REASONS.index("fell")) and np.all(res.lengths < ref.lengths)
  for w, length in enumerate(res.lengths):
    assert np.all(ends.world(w)["obs"][:, foot] == 0)
    seen = long.world(w)["obs"][:, foot]
    assert np.all(seen[:length] == 0) and seen[length] == 1
