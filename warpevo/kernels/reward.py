"""Reward terms per control step, from a library every robot draws on (warpevo.envs.TERM_KINDS).

A robot lists its terms (``env.robot.terms``: a name and a kind each, heading terms an angle); each step
computes every term separately and the reward is ``Σ_k weight[behaviour, k] · term_k``, the weights chosen
on the host for the reward variant (``env.robot.rewards``). The kinds:

- ``progress`` = (d_old − d)/dt, ``abs_progress`` = |progress|: speed toward the target (d: the torso's
  (x, y) distance to it).
- ``jump`` = |h − h_old|/dt: vertical speed (h = z − z_initial).
- ``displacement``: the torso's (x, y) distance from where the episode started (m).
- ``heading`` = step·cos(self_angle − angle): displacement along a direction relative to where the torso
  faces (step: the torso's (x, y) displacement this step, self_angle = atan2(Δy, Δx) − yaw).
- ``alive`` = 1.
- ``ctrl_sq`` = mean(ctrl²): energy.
- ``at_limit``: the number of actuated joints with |relative position| > 0.99.

The study's (docs/protocol.md, "Rewards per control step"): the Hopper's progress, abs_progress, jump and
displacement, the Ant's two heading terms (±45°), alive, ctrl_sq and at_limit.
"""

import warp as wp

from .. import envs
from .descriptors import START_X, START_Y
from .torso import joint_relative_pos, torso_pos, torso_rpy

MAX_TERMS = wp.constant(envs.MAX_TERMS)
PROGRESS = wp.constant(envs.TERM_KINDS.index("progress"))
ABS_PROGRESS = wp.constant(envs.TERM_KINDS.index("abs_progress"))
JUMP = wp.constant(envs.TERM_KINDS.index("jump"))
DISPLACEMENT = wp.constant(envs.TERM_KINDS.index("displacement"))
HEADING = wp.constant(envs.TERM_KINDS.index("heading"))
ALIVE = wp.constant(envs.TERM_KINDS.index("alive"))
CTRL_SQ = wp.constant(envs.TERM_KINDS.index("ctrl_sq"))
AT_LIMIT = wp.constant(envs.TERM_KINDS.index("at_limit"))


@wp.func
def track_state(pos: wp.vec3, z_initial: float, target: wp.vec2) -> wp.vec4:
  """(x, y, h, d): what the next step's reward compares against."""
  d = wp.length(wp.vec2(target[0] - pos[0], target[1] - pos[1]))
  return wp.vec4(pos[0], pos[1], pos[2] - z_initial, d)


@wp.func
def progress(old: wp.vec4, now: wp.vec4, target: wp.vec2, dt: float) -> float:
  """(d_old − d)/dt as (d_old² − d²)/(d_old + d)/dt: d ≈ 1000 m, where float32 resolves only ~6e-5 m."""
  dx = now[0] - old[0]
  dy = now[1] - old[1]
  closer = dx * (2.0 * target[0] - now[0] - old[0]) + dy * (2.0 * target[1] - now[1] - old[1])
  return closer / (old[3] + now[3]) / dt


@wp.func
def heading(old: wp.vec4, now: wp.vec4, yaw: float, angle: float) -> float:
  dx = now[0] - old[0]
  dy = now[1] - old[1]
  step = wp.sqrt(dx * dx + dy * dy)
  self_angle = wp.atan2(dy, dx) - yaw
  return step * wp.cos(self_angle - angle)


@wp.func
def ctrl_sq(ctrl: wp.array2d(dtype=float), w: int) -> float:
  nu = ctrl.shape[1]
  sq = float(0.0)
  for k in range(nu):
    sq += ctrl[w, k] * ctrl[w, k]
  return sq / float(nu)


@wp.func
def at_limit(
  qpos: wp.array2d(dtype=float), w: int, joint_qposadr: wp.array(dtype=int), joint_lower: wp.array(dtype=float), joint_upper: wp.array(dtype=float)
) -> float:
  n = float(0.0)
  for j in range(joint_qposadr.shape[0]):
    if wp.abs(joint_relative_pos(qpos[w, joint_qposadr[j]], joint_lower[j], joint_upper[j])) > 0.99:
      n += 1.0
  return n


@wp.func
def reward(
  # Model:
  root_kind: int,
  root_offset: wp.vec3,
  z_initial: float,
  target: wp.vec2,
  dt: float,
  joint_qposadr: wp.array(dtype=int),
  joint_lower: wp.array(dtype=float),
  joint_upper: wp.array(dtype=float),
  term_kind: wp.array(dtype=int),
  term_angle: wp.array(dtype=float),
  weights: wp.array2d(dtype=float),
  # Data in:
  qpos_in: wp.array2d(dtype=float),
  ctrl_in: wp.array2d(dtype=float),
  # In:
  behaviour_in: wp.array(dtype=int),
  descriptor_in: wp.array2d(dtype=float),
  w: int,
  # Out:
  track_out: wp.array(dtype=wp.vec4),
  return_out: wp.array(dtype=float),
  term_sum_out: wp.array2d(dtype=float),
):
  """World w's reward for the step: term_kind, term_angle (nterm,); weights (nbehaviour, nterm);
  descriptor_in (nworld, NDESC) holds the episode's start; track_out (nworld,) holds (x, y, h, d) of the
  previous step; return_out (nworld,) and term_sum_out (nworld, nterm) accumulate. A non-finite reward is
  not accumulated (termination ends that episode as non-finite)."""
  old = track_out[w]
  pos = torso_pos(root_kind, root_offset, qpos_in, w)
  now = track_state(pos, z_initial, target)
  nterm = term_kind.shape[0]
  t = wp.vector(length=MAX_TERMS, dtype=float)
  for k in range(nterm):
    kind = term_kind[k]
    if kind == PROGRESS:
      t[k] = progress(old, now, target, dt)
    elif kind == ABS_PROGRESS:
      t[k] = wp.abs(progress(old, now, target, dt))
    elif kind == JUMP:
      t[k] = wp.abs(now[2] - old[2]) / dt
    elif kind == DISPLACEMENT:
      t[k] = wp.length(wp.vec2(now[0] - descriptor_in[w, START_X], now[1] - descriptor_in[w, START_Y]))
    elif kind == HEADING:
      t[k] = heading(old, now, torso_rpy(root_kind, qpos_in, w)[2], term_angle[k])
    elif kind == ALIVE:
      t[k] = 1.0
    elif kind == CTRL_SQ:
      t[k] = ctrl_sq(ctrl_in, w)
    elif kind == AT_LIMIT:
      t[k] = at_limit(qpos_in, w, joint_qposadr, joint_lower, joint_upper)
  b = behaviour_in[w]
  r = float(0.0)
  for k in range(nterm):
    r += weights[b, k] * t[k]
  track_out[w] = now
  if not wp.isfinite(r):
    return
  return_out[w] = return_out[w] + r
  for k in range(nterm):
    term_sum_out[w, k] = term_sum_out[w, k] + t[k]
