"""MuJoCo model building and MJWarp buffer sizing for an environment.

Defaults (``PhysicsConfig``): Euler at 4 substeps of 0.004125 s (pybullet's control dt 0.0165 s), Newton
solver, elliptic friction cones (MJWarp then agrees with MuJoCo C to ~1e-7 per step). Euler is what MuJoCo-Warp is fastest with and is stable here because the
joints are undamped and the contacts are soft (MuJoCo's default solref 0.02 s is ~5 substeps).
"""

from __future__ import annotations

import mujoco
import numpy as np

from .config import PhysicsConfig
from .envs import EnvSpec

INTEGRATORS = {
  "euler": mujoco.mjtIntegrator.mjINT_EULER,
  "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
  "rk4": mujoco.mjtIntegrator.mjINT_RK4,
}
SOLVERS = {"newton": mujoco.mjtSolver.mjSOL_NEWTON, "cg": mujoco.mjtSolver.mjSOL_CG}
CONES = {"pyramidal": mujoco.mjtCone.mjCONE_PYRAMIDAL, "elliptic": mujoco.mjtCone.mjCONE_ELLIPTIC}
# What the passive-force stage (springs, dampers, gravity compensation, fluid) and the friction-loss
# constraints read: a model with none of it has those stages disabled (disable_absent).
_PASSIVE_INPUTS = (
  "jnt_stiffness",
  "jnt_stiffnesspoly",
  "dof_damping",
  "dof_dampingpoly",
  "tendon_stiffness",
  "tendon_damping",
  "actuator_damping",
  "actuator_dampingpoly",
  "body_gravcomp",
)
_FRICTIONLOSS_INPUTS = ("dof_frictionloss", "tendon_frictionloss")
# Contacts one geom can make with the floor plane, by MuJoCo geom type.
_PLANE_CONTACTS = {mujoco.mjtGeom.mjGEOM_SPHERE: 1, mujoco.mjtGeom.mjGEOM_CAPSULE: 2}


def _choice(table: dict, value: str, what: str):
  if value not in table:
    raise ValueError(f"unknown {what} {value!r}; valid choices: {', '.join(table)}")
  return table[value]


def load_model(env: EnvSpec, cfg: PhysicsConfig, lights: bool = True) -> mujoco.MjModel:
  """The environment's MJCF with the configured integrator, solver and timestep applied. ``lights=False``
  for the model a rollout steps (warpevo.rollout): only rendering reads the lights, and MJWarp places every
  light in every world with one launch each substep."""
  spec = mujoco.MjSpec.from_file(str(env.mjcf))  # a path: the MJCF's own includes and meshes resolve
  if not lights:
    for light in list(spec.lights):
      spec.delete(light)
  mjm = spec.compile()
  mjm.opt.timestep = cfg.timestep
  mjm.opt.integrator = _choice(INTEGRATORS, cfg.integrator, "physics.integrator")
  mjm.opt.solver = _choice(SOLVERS, cfg.solver, "physics.solver")
  mjm.opt.cone = _choice(CONES, cfg.cone, "physics.cone")
  mjm.opt.iterations = cfg.iterations
  mjm.opt.ls_iterations = cfg.ls_iterations
  disable_absent(mjm)
  return mjm


def disable_absent(mjm: mujoco.MjModel) -> None:
  """Disables the stages a model has no input for. MJWarp launches the passive-force kernels (and, under
  Euler, its implicit-damping test) and the friction-loss rows every substep whatever the model holds, and
  at small batches a GPU control step costs about its launches' latency. A model without springs, dampers,
  gravity compensation, fluid, flexes or plugins gets ``mjDSBL_SPRING | mjDSBL_DAMPER``; one without
  friction loss ``mjDSBL_FRICTIONLOSS``. Either leaves every result as it was, bit for bit
  (tests/test_models.py)."""

  def uses(fields: tuple[str, ...]) -> bool:
    return any(np.any(getattr(mjm, f) != 0) for f in fields)

  fluid = mjm.opt.density != 0 or mjm.opt.viscosity != 0 or np.any(mjm.opt.wind != 0)
  if not (fluid or mjm.nflex or mjm.nplugin or uses(_PASSIVE_INPUTS)):
    mjm.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_SPRING) | int(mujoco.mjtDisableBit.mjDSBL_DAMPER)
  if not uses(_FRICTIONLOSS_INPUTS):
    mjm.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_FRICTIONLOSS)


def floor_geom(mjm: mujoco.MjModel) -> int:
  return mujoco.mj_name2id(mjm, mujoco.mjtObj.mjOBJ_GEOM, "floor")


def contact_capacity(mjm: mujoco.MjModel) -> tuple[int, int]:
  """(nconmax, njmax) per world: every robot geom touching the floor at once, plus every joint limit.

  Robot geoms collide only with the floor (contype 1, conaffinity 0), so this is an upper bound; MJWarp
  still flags any overflow per world and the rollout ends such a world's episode.
  """
  floor = floor_geom(mjm)
  nconmax = 0
  for g in range(mjm.ngeom):
    if g == floor:
      continue
    if not (mjm.geom_contype[g] & mjm.geom_conaffinity[floor] or mjm.geom_conaffinity[g] & mjm.geom_contype[floor]):
      continue
    gtype = int(mjm.geom_type[g])
    if gtype not in _PLANE_CONTACTS:
      raise ValueError(f"geom {g} has type {gtype}; contact sizing knows spheres and capsules only")
    nconmax += _PLANE_CONTACTS[gtype]
  condim = int(mjm.geom_condim.max())
  rows = 2 * (condim - 1) if mjm.opt.cone == mujoco.mjtCone.mjCONE_PYRAMIDAL else condim
  nlimit = int(np.sum(mjm.jnt_limited))
  return nconmax, nconmax * rows + nlimit
