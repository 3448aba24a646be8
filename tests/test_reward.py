"""Rewards: the kernel's per-term sums and returns against a numpy transcription of docs/protocol.md's
formulas, on trajectories recorded from the rollout itself, for every variant and both behaviours."""

import dataclasses
import math

import numpy as np
import pytest
import warp as wp
from conftest import random_params

from warpevo import envs
from warpevo.config import EnvConfig, NetworkConfig, PhysicsConfig, RolloutConfig
from warpevo.network import NetworkSpec
from warpevo.rollout import Rollout

N, STEPS = 6, 25
DT = 0.0165
TARGET = np.array([1000.0, 0.0])


def record(env_name, variant, jump_weight, displacement_weight=1.0):
  """Runs STEPS control steps with termination off (no fall of any kind); returns the rollout and per-step
  qpos/ctrl."""
  env_cfg = EnvConfig(name=env_name, max_steps=1000, reward_variant=variant, jump_weight=jump_weight, displacement_weight=displacement_weight)
  spec = envs.spec(env_cfg)
  env = dataclasses.replace(spec, z_fall=-1e9, pitch_limit=1e9, fatal=(False,) * len(spec.fatal))
  nin, nout = {"hopper": (17, 3), "ant": (30, 8), "walker2d": (24, 6), "half_cheetah": (28, 6)}[env_name]
  net = NetworkSpec.build(NetworkConfig(hidden=envs.builtin_hidden(env_name)), nin, nout)
  r = Rollout(
    env,
    env_cfg,
    PhysicsConfig(),
    net,
    N,
    "cpu",
    RolloutConfig(),
  )
  params = random_params(net, N, scale=0.5)
  r.reset(params, np.arange(N) % 2, np.arange(N) + 3, np.arange(N), action_noise=0.01)
  qpos, ctrl = [], []
  with wp.ScopedDevice("cpu"):
    qpos.append(r.d.qpos.numpy().astype(np.float64))
    for _ in range(STEPS):
      r.step.run()
      qpos.append(r.d.qpos.numpy().astype(np.float64))
      ctrl.append(r.d.ctrl.numpy().astype(np.float64))
  return r, np.array(qpos), np.array(ctrl)


def hopper_terms(qpos):
  x, h = qpos[..., 0], qpos[..., 1]  # torso x; h = z − z_initial is the rootz slide itself
  d = np.hypot(TARGET[0] - x, TARGET[1] - 0.0)
  progress = (d[:-1] - d[1:]) / DT
  jump = np.abs(h[1:] - h[:-1]) / DT
  displacement = np.abs(x[1:] - x[:1])  # the planar Hopper's torso moves in x only
  return np.stack([progress, np.abs(progress), jump, displacement], -1)


def ant_terms(qpos, ctrl, lower, upper):
  x, y = qpos[..., 0], qpos[..., 1]
  w, qx, qy, qz = (qpos[..., i] for i in range(3, 7))
  yaw = np.arctan2(2 * (w * qz + qx * qy), 1 - 2 * (qy**2 + qz**2))
  dx, dy = np.diff(x, axis=0), np.diff(y, axis=0)
  step = np.hypot(dx, dy)
  self_angle = np.arctan2(dy, dx) - yaw[1:]
  rel = 2 * (qpos[1:, :, 7:] - (lower + upper) / 2) / (upper - lower)
  return np.stack(
    [
      step * np.cos(self_angle - math.pi / 4),
      step * np.cos(self_angle + math.pi / 4),
      np.ones_like(step),
      (ctrl**2).mean(-1),
      (np.abs(rel) > 0.99).sum(-1).astype(float),
    ],
    -1,
  )


@pytest.mark.parametrize("variant,jump_weight", [("paper", 2.0), ("reference_code", 1.0), ("in_place", 2.0)])
def test_hopper_rewards(variant, jump_weight):
  r, qpos, _ = record("hopper", variant, jump_weight, displacement_weight=3.0)
  terms = hopper_terms(qpos)  # (STEPS, N, 4)
  np.testing.assert_allclose(r.arrays.term_sums.numpy(), terms.sum(0), rtol=1e-3, atol=2e-3)
  W = r.weights
  assert r.layout.dt == pytest.approx(DT)
  if variant == "paper":  # hand-written: b1 = progress, b2 = w·jump − 0.5·progress
    np.testing.assert_allclose(W, [[1, 0, 0, 0], [-0.5, 0, 2.0, 0]])
  elif variant == "reference_code":  # b2 = w·jump − 0.5·|progress|
    np.testing.assert_allclose(W, [[1, 0, 0, 0], [0, -0.5, 1.0, 0]])
  else:  # b2 = the paper's − 3·(distance from the start)
    np.testing.assert_allclose(W, [[1, 0, 0, 0], [-0.5, 0, 2.0, -3.0]])
  expected = np.einsum("snk,nk->n", terms, W[np.arange(N) % 2])
  np.testing.assert_allclose(r.arrays.returns.numpy(), expected, rtol=1e-3, atol=2e-3)
  assert np.abs(terms[..., 0]).max() > 0.1  # the robots moved


@pytest.mark.parametrize("variant", ["paper", "reference_code"])
def test_ant_rewards(variant):
  r, qpos, ctrl = record("ant", variant, 2.0)
  L = r.layout
  terms = ant_terms(qpos, ctrl, L.joint_lower.astype(float), L.joint_upper.astype(float))
  np.testing.assert_allclose(r.arrays.term_sums.numpy(), terms.sum(0), rtol=1e-3, atol=1e-4)
  W = r.weights
  if variant == "paper":
    np.testing.assert_allclose(W, [[1, 0, 0, 0, 0], [0, 1, 0, 0, 0]])
  else:  # step/dt, + 0.01 − 0.01·mean(a²) − 0.1·(joints at limit)
    np.testing.assert_allclose(W, [[1 / DT, 0, 0.01, -0.01, -0.1], [0, 1 / DT, 0.01, -0.01, -0.1]])
  expected = np.einsum("snk,nk->n", terms, W[np.arange(N) % 2])
  np.testing.assert_allclose(r.arrays.returns.numpy(), expected, rtol=1e-3, atol=1e-3)
  assert terms[..., 4].sum() > 0  # the ankles start beyond their limits: the limit term is exercised


@pytest.mark.parametrize("robot,variant", [("walker2d", "progress_alive"), ("walker2d", "progress"), ("half_cheetah", "progress_alive")])
def test_forward_backward_rewards(robot, variant):
  r, qpos, _ = record(robot, variant, 2.0)
  x = qpos[..., 0]  # the planar torso's x slide
  d = np.hypot(TARGET[0] - x, TARGET[1])
  terms = np.stack([(d[:-1] - d[1:]) / DT, np.ones_like(d[1:])], -1)  # progress, alive
  np.testing.assert_allclose(r.arrays.term_sums.numpy(), terms.sum(0), rtol=1e-3, atol=2e-3)
  alive = 1.0 if variant == "progress_alive" else 0.0  # forward: progress (+ 1), backward: −progress (+ 1)
  np.testing.assert_allclose(r.weights, [[1, alive], [-1, alive]])
  expected = np.einsum("snk,nk->n", terms, r.weights[np.arange(N) % 2])
  np.testing.assert_allclose(r.arrays.returns.numpy(), expected, rtol=1e-3, atol=2e-3)
  assert np.abs(terms[..., 0]).max() > 0.1  # the robots moved


def test_unknown_variant():
  with pytest.raises(ValueError, match="'papr' for hopper; valid choices: paper, reference_code, in_place$"):
    envs.spec(EnvConfig(name="hopper", reward_variant="papr"))
  with pytest.raises(ValueError, match="'in_place' for ant; valid choices: paper, reference_code$"):
    envs.spec(EnvConfig(name="ant", reward_variant="in_place"))
