"""What the kernels need to know of a robot, read off its compiled MuJoCo model, and the network that fits
its observation and actions."""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np

from .. import physics
from ..config import NetworkConfig, PhysicsConfig
from ..network import NetworkSpec
from . import BEHAVIOURS, ROOT_PLANAR, TORSO_OBS, EnvSpec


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
  floor_geom: int
  park_qpos: np.ndarray

  @staticmethod
  def read(env: EnvSpec, mjm: mujoco.MjModel, substeps: int) -> EnvLayout:
    joints = mjm.actuator_trnid[:, 0]
    torso = mujoco.mj_name2id(mjm, mujoco.mjtObj.mjOBJ_BODY, env.torso)
    root_offset = tuple(float(v) for v in mjm.body_pos[torso]) if env.root_kind == ROOT_PLANAR else (0.0, 0.0, 0.0)
    geom_foot = np.full(mjm.ngeom, -1, dtype=np.int32)
    for i, name in enumerate(env.feet):
      geom_foot[mujoco.mj_name2id(mjm, mujoco.mjtObj.mjOBJ_GEOM, name)] = i
    # Parked worlds hang far above the floor: root z is qpos[1] (planar) or qpos[2] (free).
    park = mjm.qpos0.copy()
    park[1 if env.root_kind == ROOT_PLANAR else 2] += 1.0e4
    return EnvLayout(
      nobs=TORSO_OBS + 2 * len(joints) + len(env.feet) + BEHAVIOURS,
      nact=mjm.nu,
      nfeet=len(env.feet),
      dt=substeps * float(mjm.opt.timestep),
      root_offset=(root_offset[0], root_offset[1], root_offset[2]),
      z_initial=float(mjm.body_pos[torso][2]) if env.root_kind == ROOT_PLANAR else float(mjm.qpos0[2]),
      joint_qposadr=mjm.jnt_qposadr[joints].astype(np.int32),
      joint_dofadr=mjm.jnt_dofadr[joints].astype(np.int32),
      joint_lower=mjm.jnt_range[joints, 0].astype(np.float32),
      joint_upper=mjm.jnt_range[joints, 1].astype(np.float32),
      geom_foot=geom_foot,
      floor_geom=physics.floor_geom(mjm),
      park_qpos=park.astype(np.float32),
    )


def policy_network(env: EnvSpec, physics_cfg: PhysicsConfig, network_cfg: NetworkConfig) -> NetworkSpec:
  """The network from env's observation to its actions, as its model compiles under physics_cfg: what
  training, replay and the benchmarks must agree on for a run's θ to mean the same policy."""
  layout = EnvLayout.read(env, physics.load_model(env, physics_cfg), physics_cfg.substeps)
  return NetworkSpec.build(network_cfg, layout.nobs, layout.nact)
