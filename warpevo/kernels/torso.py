"""Torso pose and velocity from qpos/qvel, the state right after a physics step.

MJWarp's ``xpos``/``xquat`` after ``step`` still describe the state before the last integration, so
observations and rewards read the root joint's coordinates instead. Two root kinds exist:
``ROOT_PLANAR`` (slide x, slide z, hinge y, as the Hopper) and ``ROOT_FREE`` (a free joint, as the Ant).
"""

import warp as wp

from .. import envs

ROOT_PLANAR = wp.constant(envs.ROOTS.index("planar"))
ROOT_FREE = wp.constant(envs.ROOTS.index("free"))


@wp.func
def torso_pos(root_kind: int, root_offset: wp.vec3, qpos: wp.array2d(dtype=float), w: int) -> wp.vec3:
  """World position of the torso frame (its centre of mass for both models)."""
  if root_kind == ROOT_PLANAR:
    return wp.vec3(root_offset[0] + qpos[w, 0], root_offset[1], root_offset[2] + qpos[w, 1])
  return wp.vec3(qpos[w, 0], qpos[w, 1], qpos[w, 2])


@wp.func
def torso_rpy(root_kind: int, qpos: wp.array2d(dtype=float), w: int) -> wp.vec3:
  """Roll, pitch, yaw (R = Rz(yaw)·Ry(pitch)·Rx(roll), as pybullet's getEulerFromQuaternion)."""
  qw = float(1.0)
  qx = float(0.0)
  qy = float(0.0)
  qz = float(0.0)
  if root_kind == ROOT_PLANAR:
    half = 0.5 * qpos[w, 2]
    qw = wp.cos(half)
    qy = wp.sin(half)
  else:
    qw = qpos[w, 3]
    qx = qpos[w, 4]
    qy = qpos[w, 5]
    qz = qpos[w, 6]
  roll = wp.atan2(2.0 * (qw * qx + qy * qz), 1.0 - 2.0 * (qx * qx + qy * qy))
  pitch = wp.asin(wp.clamp(2.0 * (qw * qy - qz * qx), -1.0, 1.0))
  yaw = wp.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
  return wp.vec3(roll, pitch, yaw)


@wp.func
def torso_linvel(root_kind: int, qvel: wp.array2d(dtype=float), w: int) -> wp.vec3:
  """World-frame linear velocity of the torso frame."""
  if root_kind == ROOT_PLANAR:
    return wp.vec3(qvel[w, 0], 0.0, qvel[w, 1])
  return wp.vec3(qvel[w, 0], qvel[w, 1], qvel[w, 2])


@wp.func
def joint_relative_pos(q: float, lower: float, upper: float) -> float:
  """Joint position scaled to [-1, 1] over its range: 2·(q − mid)/(upper − lower)."""
  return 2.0 * (q - 0.5 * (lower + upper)) / (upper - lower)
