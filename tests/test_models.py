"""The MJCF models against docs/protocol.md's numbers, and MJWarp's CPU step against MuJoCo C."""

import mujoco
import mujoco_warp as mjw
import numpy as np
import pytest
import warp as wp

from tools.benchmarks import timing
from warpevo import envs, physics
from warpevo.config import EnvConfig, PhysicsConfig

ROBOTS = ["hopper", "ant", "walker2d", "half_cheetah"]


def model(name, lights=True):
  variant = "progress" if name in ("walker2d", "half_cheetah") else "paper"
  return physics.load_model(envs.spec(EnvConfig(name=name, reward_variant=variant)), PhysicsConfig(), lights=lights)


def test_masses_density_1000():
  h, a = model("hopper"), model("ant")
  assert h.body_mass.sum() == pytest.approx(15.82, abs=0.01)
  assert a.body_mass.sum() == pytest.approx(182.2, abs=0.05)
  sphere = a.geom(a.geom("torso_geom").id)
  assert 1000 * 4 / 3 * np.pi * sphere.size[0] ** 3 == pytest.approx(65.45, abs=0.01)
  # Walker2d: the Hopper's torso (3.665 kg) and two of its legs with a 0.2 m foot (4.058 + 2.781 + 3.167 kg).
  assert model("walker2d").body_mass.sum() == pytest.approx(23.68, abs=0.01)
  cheetah = model("half_cheetah")
  assert cheetah.body_mass.sum() == pytest.approx(21.18, abs=0.01)
  r = 0.046  # every capsule's radius; the torso's half-length 0.5, the others' as pybullet's sizes
  half = {"torso_geom": 0.5, "head_geom": 0.15, "bthigh_geom": 0.145, "bshin_geom": 0.15, "bfoot_geom": 0.094}
  half |= {"fthigh_geom": 0.133, "fshin_geom": 0.106, "ffoot_geom": 0.07}
  capsules = sum(1000 * (np.pi * r * r * 2 * h + 4 / 3 * np.pi * r**3) for h in half.values())
  assert cheetah.body_mass.sum() == pytest.approx(capsules, rel=1e-6)


GEARS = {
  "hopper": [75.0] * 3,  # pybullet's power 0.75 · 100
  "ant": [250.0] * 8,  # 2.5 · 100
  "walker2d": [40.0, 40.0, 12.0, 40.0, 40.0, 12.0],  # 0.40 · (100, 100, 30) per leg
  "half_cheetah": [108.0, 81.0, 54.0, 126.0, 54.0, 27.0],  # 0.90 · (120, 90, 60, 140, 60, 30)
}


@pytest.mark.parametrize("name", ROBOTS)
def test_torque_limits(name):
  torque = np.array(GEARS[name])
  m = model(name)
  d = mujoco.MjData(m)
  dofs = m.jnt_dofadr[m.actuator_trnid[:, 0]]
  d.ctrl[:] = 5.0  # beyond the range: clipped to 1
  mujoco.mj_forward(m, d)
  np.testing.assert_allclose(d.qfrc_actuator[dofs], torque)
  d.ctrl[:] = -0.5
  mujoco.mj_forward(m, d)
  np.testing.assert_allclose(d.qfrc_actuator[dofs], -0.5 * torque)


def test_joint_ranges_and_dt():
  h = model("hopper")
  deg = np.rad2deg(h.jnt_range[3:])
  np.testing.assert_allclose(deg, [[-150, 0], [-150, 0], [-45, 45]], atol=1e-9)
  assert h.opt.timestep * 4 == pytest.approx(0.0165)
  assert np.all(h.dof_damping == 0)
  a = model("ant")
  ankles = np.rad2deg(a.jnt_range[[2, 4, 6, 8]])
  np.testing.assert_allclose(ankles, [[30, 100], [-100, -30], [-100, -30], [30, 100]], atol=1e-9)
  floor = physics.floor_geom(a)
  assert a.geom_friction[floor, 0] == pytest.approx(0.8)


@pytest.mark.parametrize("name", ROBOTS)
def test_mjwarp_cpu_matches_mujoco_c(name):
  """200 steps under random controls, through falls and ground impacts. Each MJWarp step starts from
  MuJoCo C's state and must land within 1e-5 of C's next qpos; the free-running MJWarp trajectory must
  stay within 2e-3 of C's over the first 100 steps (float32 vs float64 through contact events).
  (With pyramidal cones the per-step error is ~1e-3: MJWarp's contact tangent frames differ from C's.)"""
  m = model(name)
  rng = np.random.default_rng(0)
  ctrls = rng.uniform(-1, 1, (200, m.nu))
  d = mujoco.MjData(m)
  with wp.ScopedDevice("cpu"):
    mm = mjw.put_model(m)
    nconmax, njmax = physics.contact_capacity(m)
    stepped = mjw.make_data(m, nworld=1, nconmax=nconmax, njmax=njmax)
    free = mjw.make_data(m, nworld=1, nconmax=nconmax, njmax=njmax)
    worst_step, worst_free = 0.0, 0.0
    for i, c in enumerate(ctrls):
      for name_, value in (("qpos", d.qpos), ("qvel", d.qvel), ("qacc_warmstart", d.qacc_warmstart), ("ctrl", c)):
        getattr(stepped, name_).assign(value[None].astype(np.float32))
      free.ctrl.assign(c[None].astype(np.float32))
      d.ctrl[:] = c
      mujoco.mj_step(m, d)
      mjw.step(mm, stepped)
      mjw.step(mm, free)
      worst_step = max(worst_step, np.abs(stepped.qpos.numpy()[0] - d.qpos).max())
      if i < 100:
        worst_free = max(worst_free, np.abs(free.qpos.numpy()[0] - d.qpos).max())
  assert worst_step < 1e-5
  assert worst_free < 2e-3
  assert np.abs(d.qpos - m.qpos0).max() > 0.05  # it moved


ABSENT = int(mujoco.mjtDisableBit.mjDSBL_SPRING | mujoco.mjtDisableBit.mjDSBL_DAMPER | mujoco.mjtDisableBit.mjDSBL_FRICTIONLOSS)


def _stepped(models: list[mujoco.MjModel]) -> tuple[list, list[int]]:
  """Each model's 4 worlds after 40 MJWarp steps under the same random controls from the same states, and
  the launches of its first step."""
  m = models[0]
  rng = np.random.default_rng(1)
  ctrls = rng.uniform(-1, 1, (40, 4, m.nu)).astype(np.float32)
  qpos = (m.qpos0 + rng.uniform(-0.1, 0.1, (4, m.nq))).astype(np.float32)
  states, launches = [], []
  for mj in models:
    with wp.ScopedDevice("cpu"):
      mm = mjw.put_model(mj)
      nconmax, njmax = physics.contact_capacity(mj)
      d = mjw.make_data(mj, nworld=4, nconmax=nconmax, njmax=njmax)
      d.qpos.assign(qpos)
      for i, c in enumerate(ctrls):
        d.ctrl.assign(c)
        if i == 0:
          with timing.counted_launches() as n:
            mjw.step(mm, d)
          launches.append(n[0])
        else:
          mjw.step(mm, d)
      states.append((d.qpos.numpy(), d.qvel.numpy()))
  assert np.abs(states[0][0] - qpos).max() > 0.05  # it moved
  return states, launches


@pytest.mark.parametrize("name", ROBOTS)
def test_absent_stages_are_disabled_with_the_same_physics(name):
  """No robot has springs, dampers or friction loss, so load_model disables those stages: MJWarp launches
  fewer kernels per step and lands on the same states, bit for bit, as with them enabled."""
  m = model(name)
  assert m.opt.disableflags & ABSENT == ABSENT
  full = model(name)
  full.opt.disableflags &= ~ABSENT
  states, launches = _stepped([m, full])
  assert launches[0] < launches[1]
  for a, b in zip(*states, strict=True):
    np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("name", ROBOTS)
def test_the_stepped_model_drops_the_lights_with_the_same_physics(name):
  """The model MJWarp steps has no lights (rendering keeps them): one launch fewer per step, the same
  states bit for bit."""
  lit, dark = model(name), model(name, lights=False)
  assert lit.nlight == 1 and dark.nlight == 0
  assert (dark.nbody, dark.ngeom, dark.nq, dark.opt.disableflags) == (lit.nbody, lit.ngeom, lit.nq, lit.opt.disableflags)
  states, launches = _stepped([dark, lit])
  assert launches[0] == launches[1] - 1
  for a, b in zip(*states, strict=True):
    np.testing.assert_array_equal(a, b)


def test_a_robot_with_damping_or_friction_loss_keeps_those_stages():
  m = model("hopper")
  m.opt.disableflags = 0
  m.dof_damping[3] = 0.1
  physics.disable_absent(m)
  assert m.opt.disableflags == int(mujoco.mjtDisableBit.mjDSBL_FRICTIONLOSS)
  m.opt.disableflags, m.dof_damping[3], m.dof_frictionloss[4] = 0, 0.0, 0.2
  physics.disable_absent(m)
  assert m.opt.disableflags == int(mujoco.mjtDisableBit.mjDSBL_SPRING | mujoco.mjtDisableBit.mjDSBL_DAMPER)
  m.opt.disableflags, m.dof_frictionloss[4], m.opt.viscosity = 0, 0.0, 0.5
  physics.disable_absent(m)
  assert m.opt.disableflags == int(mujoco.mjtDisableBit.mjDSBL_FRICTIONLOSS)


def test_contact_capacity_from_model():
  assert physics.contact_capacity(model("hopper")) == (8, 8 * 3 + 3)  # elliptic: condim rows per contact
  assert physics.contact_capacity(model("ant")) == (25, 25 * 3 + 8)
  pyramidal = physics.load_model(envs.spec(EnvConfig(name="ant")), PhysicsConfig(cone="pyramidal"))
  assert physics.contact_capacity(pyramidal) == (25, 25 * 4 + 8)


def test_new_robots_limp():
  """Unactuated for 2 s: the Walker2d collapses below its z_fall (0.8 m); the HalfCheetah sinks onto its two
  feet, held by its joint limits, no thigh or shin (the contacts that end its episode) on the floor."""
  for name in ("walker2d", "half_cheetah"):
    m = model(name)
    d = mujoco.MjData(m)
    for _ in range(int(2.0 / m.opt.timestep)):
      mujoco.mj_step(m, d)
    spec = envs.spec(EnvConfig(name=name, reward_variant="progress"))
    z = d.xpos[m.body(spec.torso).id][2]
    floor = physics.floor_geom(m)
    touching = {m.geom(int(g)).name for c in d.contact[: d.ncon] for g in c.geom if floor in c.geom and g != floor}
    if name == "walker2d":
      assert z < spec.z_fall
    else:
      assert touching == {"bfoot_geom", "ffoot_geom"} and 0.2 < z < 0.6
