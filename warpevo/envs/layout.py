"""What the kernels need to know of a robot, read off its compiled MuJoCo model, and the network that fits
its observation and actions."""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np

from .. import physics
from ..config import NetworkConfig, PhysicsConfig
from ..network import NetworkSpec
from . import BEHAVIOURS, ROOTS, TORSO_OBS, EnvSpec

PLANAR = ROOTS.index("planar")


@dataclasses.dataclass(frozen=True)
class EnvLayout:
  """What the kernels need to know of a model, read off the compiled MuJoCo model."""

  nobs: int
  nact: int
  nfeet: int
  dt: float
  root_offset: tuple[float, float, float]
  z_initial: float
  joint_qposadr: np.ndarray
  joint_dofadr: np.ndarray
  joint_lower: np.ndarray
  joint_upper: np.ndarray
  geom_foot: np.ndarray
  foot_fatal: np.ndarray  # (max(nfeet, 1),) 1 where a foot's floor contact is a fall
  floor_geom: int
  park_qpos: np.ndarray
  obs_bases: tuple[int, int, int, int]  # where the torso, joints, feet and behaviour blocks start (−1: absent)

  @staticmethod
  def read(env: EnvSpec, mjm: mujoco.MjModel, substeps: int) -> EnvLayout:
    """Raises ValueError where env names what mjm lacks: its torso, a foot, the root joint it declares."""
    joints = mjm.actuator_trnid[:, 0]
    torso = _named(mjm, mujoco.mjtObj.mjOBJ_BODY, env.torso, "env.robot.torso body")
    _check_root(env, mjm, torso)
    planar = env.root_kind == PLANAR
    root_offset = tuple(float(v) for v in mjm.body_pos[torso]) if planar else (0.0, 0.0, 0.0)
    geom_foot = np.full(mjm.ngeom, -1, dtype=np.int32)
    for i, name in enumerate(env.feet):
      geom_foot[_named(mjm, mujoco.mjtObj.mjOBJ_GEOM, name, "env.robot.feet geom")] = i
    # Parked worlds hang far above the floor: root z is qpos[1] (planar) or qpos[2] (free).
    park = mjm.qpos0.copy()
    park[1 if planar else 2] += 1.0e4
    sizes = {"torso": TORSO_OBS, "joints": 2 * len(joints), "feet": len(env.feet)}
    bases = {block: sum(sizes[b] for b in env.observation[:i]) for i, block in enumerate(env.observation)}
    nobs = sum(sizes[b] for b in env.observation) + BEHAVIOURS
    return EnvLayout(
      nobs=nobs,
      nact=mjm.nu,
      nfeet=len(env.feet),
      dt=substeps * float(mjm.opt.timestep),
      root_offset=(root_offset[0], root_offset[1], root_offset[2]),
      z_initial=float(mjm.body_pos[torso][2]) if planar else float(mjm.qpos0[2]),
      joint_qposadr=mjm.jnt_qposadr[joints].astype(np.int32),
      joint_dofadr=mjm.jnt_dofadr[joints].astype(np.int32),
      joint_lower=mjm.jnt_range[joints, 0].astype(np.float32),
      joint_upper=mjm.jnt_range[joints, 1].astype(np.float32),
      geom_foot=geom_foot,
      foot_fatal=np.array(env.fatal or (False,), dtype=np.int32),
      floor_geom=physics.floor_geom(mjm),
      park_qpos=park.astype(np.float32),
      obs_bases=(bases.get("torso", -1), bases.get("joints", -1), bases.get("feet", -1), nobs - BEHAVIOURS),
    )


def _named(mjm: mujoco.MjModel, kind, name: str, what: str) -> int:
  i = mujoco.mj_name2id(mjm, kind, name)
  if i < 0:
    raise ValueError(f"{what} {name!r} is not in the model")
  return i


def _check_root(env: EnvSpec, mjm: mujoco.MjModel, torso: int) -> None:
  """The root kinds' coordinates are where the kernels read them: planar's slide x, slide z, hinge y as
  qpos 0..2, free's position and quaternion as qpos 0..6."""
  J = mujoco.mjtJoint
  want = [J.mjJNT_SLIDE, J.mjJNT_SLIDE, J.mjJNT_HINGE] if env.root_kind == PLANAR else [J.mjJNT_FREE]
  axes = [(1, 0, 0), (0, 0, 1), (0, 1, 0)] if env.root_kind == PLANAR else [None]
  got = [int(t) for t in mjm.jnt_type[: len(want)]]
  ok = got == [int(t) for t in want] and all(a is None or np.allclose(mjm.jnt_axis[j], a) for j, a in enumerate(axes))
  if not ok or mjm.jnt_bodyid[0] != torso:
    root = ROOTS[env.root_kind]
    raise ValueError(
      f"env.robot.root {root!r} needs the torso's first joints to be {'slide x, slide z, hinge y' if root == 'planar' else 'a free joint'}; valid choices: {', '.join(ROOTS)}"
    )


def policy_network(env: EnvSpec, physics_cfg: PhysicsConfig, network_cfg: NetworkConfig) -> NetworkSpec:
  """The network from env's observation to its actions, as its model compiles under physics_cfg: what
  training, replay and the benchmarks must agree on for a run's θ to mean the same policy."""
  layout = EnvLayout.read(env, physics.load_model(env, physics_cfg), physics_cfg.substeps)
  return NetworkSpec.build(network_cfg, layout.nobs, layout.nact)
