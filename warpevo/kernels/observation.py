"""Observation: the layout of docs/protocol.md ("Observation"), clipped to ±5.

Blocks, each where its robot's ``env.robot.observation`` puts it (a base offset, −1 when left out):
torso ``[z − z_initial, sin(angle_to_target), cos(angle_to_target), 0.3·vx, 0.3·vy, 0.3·vz, roll, pitch]``
with the velocity rotated into the yaw frame; joints ``(2·(q − mid)/(upper − lower), 0.1·qdot)`` per
actuated joint; feet, the contacts of the previous step (in the robot's order). The behaviour inputs
``b1, b2`` always come last.
"""

import warp as wp

from .. import envs
from .torso import joint_relative_pos, torso_linvel, torso_pos, torso_rpy

OBS_CLIP = wp.constant(5.0)
TORSO_OBS = wp.constant(envs.TORSO_OBS)


@wp.func
def observe_world(
  # Model:
  root_kind: int,
  root_offset: wp.vec3,
  z_initial: float,
  target: wp.vec2,
  joint_qposadr: wp.array(dtype=int),
  joint_dofadr: wp.array(dtype=int),
  joint_lower: wp.array(dtype=float),
  joint_upper: wp.array(dtype=float),
  behaviour_value: float,
  torso_base: int,
  joints_base: int,
  feet_base: int,
  behaviour_base: int,
  # Data in:
  qpos_in: wp.array2d(dtype=float),
  qvel_in: wp.array2d(dtype=float),
  # In:
  feet_contact_in: wp.array2d(dtype=float),
  behaviour_in: wp.array(dtype=int),
  w: int,
  # Out:
  obs_out: wp.array2d(dtype=float),
):
  """World w's raw observation into obs_out (nworld, nobs); behaviour_in: 0 or 1 per world (nworld,); the
  bases: where each block starts in obs_out (EnvLayout.obs_bases), −1 for a block the robot does not
  observe."""
  if torso_base >= 0:
    pos = torso_pos(root_kind, root_offset, qpos_in, w)
    rpy = torso_rpy(root_kind, qpos_in, w)
    vel = torso_linvel(root_kind, qvel_in, w)
    yaw = rpy[2]
    angle_to_target = wp.atan2(target[1] - pos[1], target[0] - pos[0]) - yaw
    cy = wp.cos(yaw)
    sy = wp.sin(yaw)
    o = wp.vector(
      pos[2] - z_initial,
      wp.sin(angle_to_target),
      wp.cos(angle_to_target),
      0.3 * (cy * vel[0] + sy * vel[1]),
      0.3 * (-sy * vel[0] + cy * vel[1]),
      0.3 * vel[2],
      rpy[0],
      rpy[1],
      length=TORSO_OBS,
      dtype=float,
    )
    for i in range(TORSO_OBS):
      obs_out[w, torso_base + i] = wp.clamp(o[i], -OBS_CLIP, OBS_CLIP)
  if joints_base >= 0:
    for j in range(joint_qposadr.shape[0]):
      rel = joint_relative_pos(qpos_in[w, joint_qposadr[j]], joint_lower[j], joint_upper[j])
      obs_out[w, joints_base + 2 * j] = wp.clamp(rel, -OBS_CLIP, OBS_CLIP)
      obs_out[w, joints_base + 1 + 2 * j] = wp.clamp(0.1 * qvel_in[w, joint_dofadr[j]], -OBS_CLIP, OBS_CLIP)
  if feet_base >= 0:
    for f in range(feet_contact_in.shape[1]):
      obs_out[w, feet_base + f] = feet_contact_in[w, f]
  b = behaviour_in[w]
  obs_out[w, behaviour_base] = wp.where(b == 0, behaviour_value, 0.0)
  obs_out[w, behaviour_base + 1] = wp.where(b == 1, behaviour_value, 0.0)
