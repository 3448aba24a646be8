"""A control step's outcome, one thread per world right after the physics: observation → reward →
descriptors → termination (each its own module's function), then the feet contacts cleared for the contact
pass that follows. One launch where there were five: at small batches a control step costs about its
launches' latency, and none of these does enough work to pay for a launch of its own."""

import warp as wp

from .descriptors import describe
from .observation import observe_world
from .reward import reward
from .termination import terminate


@wp.kernel
def outcome(
  # Model, observation (observation.observe_world's):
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
  # Model, reward:
  dt: float,
  term_kind: wp.array(dtype=int),
  term_angle: wp.array(dtype=float),
  weights: wp.array2d(dtype=float),
  # Model, termination:
  z_fall: float,
  pitch_limit: float,
  max_steps: int,
  overflow_mask: int,
  park_qpos: wp.array(dtype=float),
  foot_fatal: wp.array(dtype=int),
  # Data in:
  overflow_in: wp.array(dtype=int),
  # In:
  behaviour_in: wp.array(dtype=int),
  # Data out:
  qpos_out: wp.array2d(dtype=float),
  qvel_out: wp.array2d(dtype=float),
  ctrl_out: wp.array2d(dtype=float),
  # Out:
  feet_contact_out: wp.array2d(dtype=float),
  obs_out: wp.array2d(dtype=float),
  track_out: wp.array(dtype=wp.vec4),
  return_out: wp.array(dtype=float),
  term_sum_out: wp.array2d(dtype=float),
  descriptor_out: wp.array2d(dtype=float),
  length_out: wp.array(dtype=int),
  reason_out: wp.array(dtype=int),
  done_out: wp.array(dtype=int),
  episode_overflow_out: wp.array(dtype=int),
):
  """A live world's step, in the order each part needs: the observation, reward, descriptors and
  termination all see the state after the physics (qpos, qvel, ctrl) and the feet contacts of the previous
  step (feet_contact_out, nworld × nfeet); termination then parks a finished world. Every world's feet
  contacts are zeroed last, for contacts.feet_contact to fill."""
  w = wp.tid()
  if done_out[w] == 0:
    observe_world(
      root_kind,
      root_offset,
      z_initial,
      target,
      joint_qposadr,
      joint_dofadr,
      joint_lower,
      joint_upper,
      behaviour_value,
      torso_base,
      joints_base,
      feet_base,
      behaviour_base,
      qpos_out,
      qvel_out,
      feet_contact_out,
      behaviour_in,
      w,
      obs_out,
    )
    reward(
      root_kind,
      root_offset,
      z_initial,
      target,
      dt,
      joint_qposadr,
      joint_lower,
      joint_upper,
      term_kind,
      term_angle,
      weights,
      qpos_out,
      ctrl_out,
      behaviour_in,
      descriptor_out,
      w,
      track_out,
      return_out,
      term_sum_out,
    )
    describe(root_kind, root_offset, qpos_out, feet_contact_out, w, descriptor_out)
    terminate(
      root_kind,
      root_offset,
      z_fall,
      pitch_limit,
      max_steps,
      overflow_mask,
      park_qpos,
      foot_fatal,
      overflow_in,
      return_out,
      feet_contact_out,
      w,
      qpos_out,
      qvel_out,
      ctrl_out,
      length_out,
      reason_out,
      done_out,
      episode_overflow_out,
    )
  for f in range(feet_contact_out.shape[1]):
    feet_contact_out[w, f] = 0.0
