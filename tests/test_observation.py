"""Observation layout and values against hand-computed states (docs/protocol.md, "Observation")."""

import dataclasses
import math

import numpy as np
import pytest
import warp as wp

from warpevo import envs
from warpevo.config import EnvConfig, NetworkConfig, PhysicsConfig
from warpevo.network import NetworkSpec
from warpevo.rollout import Rollout

RANGE_THIGH = (math.radians(-150), 0.0)
RANGE_FOOT = (math.radians(-45), math.radians(45))


def observe(r, qpos, qvel, feet, behaviour):
  """The observation of a posed state: a control step's outcome observes it before anything else."""
  n = r.nworld
  r.d.qpos.assign(np.tile(np.asarray(qpos, np.float32), (n, 1)))
  r.d.qvel.assign(np.tile(np.asarray(qvel, np.float32), (n, 1)))
  r.arrays.feet.assign(np.tile(np.asarray(feet, np.float32), (n, 1)))
  r.arrays.behaviour.assign(np.full(n, behaviour, np.int32))
  r.arrays.done.zero_()
  with wp.ScopedDevice(r.device):
    r.step.outcome()
  return r.arrays.obs.numpy()[0]


def rel(q, lo, hi):
  return 2 * (q - (lo + hi) / 2) / (hi - lo)


def test_hopper_posed(hopper4):
  qpos = [0.7, 0.3, 0.2, -0.5, -1.0, 0.3]  # x, z (torso at 1.25 + 0.3), pitch, thigh, leg, foot
  qvel = [1.0, -0.4, 0.6, 2.0, -3.0, 10.0]
  o = observe(hopper4, qpos, qvel, [1.0], behaviour=0)
  expected = [
    0.3,  # z − z_initial
    0.0,
    1.0,  # sin, cos of the angle to (1000, 0): straight ahead
    0.3 * 1.0,
    0.0,
    0.3 * -0.4,  # 0.3·v in the yaw frame
    0.0,
    0.2,  # roll, pitch
    rel(-0.5, *RANGE_THIGH),
    0.2,
    rel(-1.0, *RANGE_THIGH),
    -0.3,
    rel(0.3, *RANGE_FOOT),
    1.0,
    1.0,  # foot contact (previous step's)
    5.0,
    0.0,  # behaviour 1
  ]
  assert o.shape == (17,)
  np.testing.assert_allclose(o, expected, atol=1e-6)
  o2 = observe(hopper4, qpos, qvel, [0.0], behaviour=1)
  np.testing.assert_allclose(o2[-3:], [0.0, 0.0, 5.0])


def test_ant_posed_with_yaw_and_clip(ant4):
  yaw = 0.5
  joints = [0.1, 1.0, -0.2, -1.0, 0.3, -1.2, -0.4, 1.2]
  qpos = [2.0, 1.0, 0.6, math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)] + joints
  qvel = [0.4, -0.2, 0.1, 0.0, 0.0, 0.0] + [100.0, 0, 0, 0, 0, 0, 0, -3.0]
  o = observe(ant4, qpos, qvel, [1.0, 0.0, 0.0, 1.0], behaviour=1)
  assert o.shape == (30,)
  angle = math.atan2(0 - 1.0, 1000 - 2.0) - yaw
  vx = math.cos(yaw) * 0.4 + math.sin(yaw) * -0.2
  vy = -math.sin(yaw) * 0.4 + math.cos(yaw) * -0.2
  np.testing.assert_allclose(o[:8], [0.6 - 0.75, math.sin(angle), math.cos(angle), 0.3 * vx, 0.3 * vy, 0.03, 0.0, 0.0], atol=1e-6)
  hip = (math.radians(-40), math.radians(40))
  ankle_fl = (math.radians(30), math.radians(100))
  assert o[8] == pytest.approx(rel(0.1, *hip), abs=1e-6)
  assert o[9] == 5.0  # 0.1 · 100 clipped to 5
  assert o[10] == pytest.approx(rel(1.0, *ankle_fl), abs=1e-6)
  assert o[23] == pytest.approx(-0.3, abs=1e-6)
  np.testing.assert_allclose(o[24:], [1, 0, 0, 1, 0, 5])


def test_blocks_go_where_the_robot_lists_them(hopper4):
  """A robot that observes its feet, then its torso, and not its joints: the same values, moved."""
  robot = dataclasses.replace(envs.robot_of(EnvConfig(name="hopper")), observation=["feet", "torso"])
  env_cfg = EnvConfig(name="hopper", robot=robot)
  net = NetworkSpec.build(NetworkConfig(hidden=8), 1 + 8 + 2, 3)
  r = Rollout(envs.spec(env_cfg), env_cfg, PhysicsConfig(), net, 4, "cpu")
  qpos, qvel = [0.7, 0.3, 0.2, -0.5, -1.0, 0.3], [1.0, -0.4, 0.6, 2.0, -3.0, 10.0]
  full = observe(hopper4, qpos, qvel, [1.0], behaviour=1)
  moved = observe(r, qpos, qvel, [1.0], behaviour=1)
  assert r.layout.nobs == 11 and r.layout.obs_bases == (1, -1, 0, 9)
  np.testing.assert_array_equal(moved, np.concatenate([full[14:15], full[:8], full[15:]]))
