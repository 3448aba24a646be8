"""Termination: ends a world's episode and parks its robot so it costs no contacts while frozen.

Reasons (``reason_out``): RUNNING 0, FELL 1 (torso z ≤ z_fall, |pitch| ≥ pitch_limit, or a floor contact of
a foot the robot names fatal, as the previous step observed it), TIMEOUT 2 (the step
limit), NONFINITE 3 (non-finite qpos, qvel, ctrl or return), OVERFLOW 4 (an MJWarp capacity overflow in the world).
The world's MJWarp overflow bits as its episode ends are kept in ``episode_overflow_out`` (they are sticky from the
reset on, so they tell what happened during the live steps: e.g. a line search that hit ``ls_iterations``).
A finished world's qpos is set to ``park_qpos`` (the reset pose lifted far above the floor) and its qvel to
zero (ctrl too), so it generates no contacts that could overflow the buffers the live worlds share.
"""

import warp as wp

from .torso import torso_pos, torso_rpy

REASONS = ("running", "fell", "timeout", "nonfinite", "overflow")  # a reason's code is its index (host and kernels)
RUNNING = wp.constant(REASONS.index("running"))
FELL = wp.constant(REASONS.index("fell"))
TIMEOUT = wp.constant(REASONS.index("timeout"))
NONFINITE = wp.constant(REASONS.index("nonfinite"))
OVERFLOW = wp.constant(REASONS.index("overflow"))


@wp.func
def terminate(
  # Model:
  root_kind: int,
  root_offset: wp.vec3,
  z_fall: float,
  pitch_limit: float,
  max_steps: int,
  overflow_mask: int,
  park_qpos: wp.array(dtype=float),
  foot_fatal: wp.array(dtype=int),
  # Data in:
  overflow_in: wp.array(dtype=int),
  # In:
  return_in: wp.array(dtype=float),
  feet_contact_in: wp.array2d(dtype=float),
  w: int,
  # Data out:
  qpos_out: wp.array2d(dtype=float),
  qvel_out: wp.array2d(dtype=float),
  ctrl_out: wp.array2d(dtype=float),
  # Out:
  length_out: wp.array(dtype=int),
  reason_out: wp.array(dtype=int),
  done_out: wp.array(dtype=int),
  episode_overflow_out: wp.array(dtype=int),
):
  """World w's live step counted, its episode ended if it must: foot_fatal (nfeet,): 1 where a foot's floor
  contact is a fall; length_out (nworld,) counts live control steps."""
  length = length_out[w] + 1
  length_out[w] = length
  finite = wp.isfinite(return_in[w])
  for i in range(qpos_out.shape[1]):
    finite = finite and wp.isfinite(qpos_out[w, i])
  for i in range(qvel_out.shape[1]):
    finite = finite and wp.isfinite(qvel_out[w, i])
  for i in range(ctrl_out.shape[1]):
    finite = finite and wp.isfinite(ctrl_out[w, i])
  reason = RUNNING
  if not finite:
    reason = NONFINITE
  elif (overflow_in[w] & overflow_mask) != 0:
    reason = OVERFLOW
  else:
    z = torso_pos(root_kind, root_offset, qpos_out, w)[2]
    pitch = torso_rpy(root_kind, qpos_out, w)[1]
    fatal = z <= z_fall or wp.abs(pitch) >= pitch_limit
    for f in range(foot_fatal.shape[0]):
      fatal = fatal or (foot_fatal[f] != 0 and feet_contact_in[w, f] != 0.0)
    if fatal:
      reason = FELL
    elif length >= max_steps:
      reason = TIMEOUT
  if reason == RUNNING:
    return
  reason_out[w] = reason
  done_out[w] = 1
  episode_overflow_out[w] = overflow_in[w]
  for i in range(qpos_out.shape[1]):
    qpos_out[w, i] = park_qpos[i]
  for i in range(qvel_out.shape[1]):
    qvel_out[w, i] = 0.0
  for i in range(ctrl_out.shape[1]):
    ctrl_out[w, i] = 0.0
