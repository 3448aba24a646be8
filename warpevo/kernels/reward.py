"""Reward terms per control step: the study's behaviour rewards ("The Role of Modularity and Neuro-Regulation
for the Production of Multiple Behaviors" and its evorobotpy code; docs/protocol.md, "Rewards per control step").

Each step computes every term separately; the reward is ``Σ_k weight[behaviour, k] · term_k``, with the
weights chosen on the host for the variant (paper or reference code). Terms, by ``reward_kind``:

- ``REWARD_HOPPER``: progress = (d_old − d)/dt, |progress|, jump = |h − h_old|/dt, displacement = the torso's
  (x, y) distance from where the episode started (m; weighted only by the ``in_place`` variant).
- ``REWARD_ANT``: left = step·cos(self_angle − π/4), right = step·cos(self_angle + π/4), alive = 1,
  ctrl_sq = mean(ctrl²), at_limit = number of joints with |relative position| > 0.99.

d is the torso's (x, y) distance to the target, h = z − z_initial, step the torso's (x, y) displacement and
self_angle = atan2(Δy, Δx) − yaw.
"""

import warp as wp

from .. import envs
from .descriptors import START_X, START_Y
from .torso import joint_relative_pos, torso_pos, torso_rpy

REWARD_HOPPER = wp.constant(envs.REWARD_HOPPER)
REWARD_ANT = wp.constant(envs.REWARD_ANT)


@wp.func
def track_state(pos: wp.vec3, z_initial: float, target: wp.vec2) -> wp.vec4:
  """(x, y, h, d): what the next step's reward compares against."""
  d = wp.length(wp.vec2(target[0] - pos[0], target[1] - pos[1]))
  return wp.vec4(pos[0], pos[1], pos[2] - z_initial, d)


@wp.kernel
def reward(
  # Model:
  reward_kind: int,
  root_kind: int,
  root_offset: wp.vec3,
  z_initial: float,
  target: wp.vec2,
  dt: float,
  joint_qposadr: wp.array(dtype=int),
  joint_lower: wp.array(dtype=float),
  joint_upper: wp.array(dtype=float),
  weights: wp.array2d(dtype=float),
  # Data in:
  qpos_in: wp.array2d(dtype=float),
  ctrl_in: wp.array2d(dtype=float),
  # In:
  behaviour_in: wp.array(dtype=int),
  done_in: wp.array(dtype=int),
  descriptor_in: wp.array2d(dtype=float),
  # Data out:
  track_out: wp.array(dtype=wp.vec4),
  # Out:
  return_out: wp.array(dtype=float),
  term_sum_out: wp.array2d(dtype=float),
):
  """weights (nbehaviour, nterm); descriptor_in (nworld, NDESC) holds the episode's start; track_out (nworld,)
  holds (x, y, h, d) of the previous step; return_out
  (nworld,) and term_sum_out (nworld, nterm) accumulate. A non-finite reward is not accumulated (the
  termination kernel ends that episode as non-finite)."""
  w = wp.tid()
  if done_in[w] != 0:
    return
  old = track_out[w]
  pos = torso_pos(root_kind, root_offset, qpos_in, w)
  now = track_state(pos, z_initial, target)
  t = wp.vector(0.0, 0.0, 0.0, 0.0, 0.0, length=5, dtype=float)
  if reward_kind == REWARD_HOPPER:
    # d_old − d as (d_old² − d²)/(d_old + d): d ≈ 1000 m, where float32 resolves only ~6e-5 m.
    dx = now[0] - old[0]
    dy = now[1] - old[1]
    closer = dx * (2.0 * target[0] - now[0] - old[0]) + dy * (2.0 * target[1] - now[1] - old[1])
    progress = closer / (old[3] + now[3]) / dt
    t[0] = progress
    t[1] = wp.abs(progress)
    t[2] = wp.abs(now[2] - old[2]) / dt
    t[3] = wp.length(wp.vec2(now[0] - descriptor_in[w, START_X], now[1] - descriptor_in[w, START_Y]))
  else:
    dx = now[0] - old[0]
    dy = now[1] - old[1]
    step = wp.sqrt(dx * dx + dy * dy)
    yaw = torso_rpy(root_kind, qpos_in, w)[2]
    self_angle = wp.atan2(dy, dx) - yaw
    t[0] = step * wp.cos(self_angle - 0.25 * wp.pi)
    t[1] = step * wp.cos(self_angle + 0.25 * wp.pi)
    t[2] = 1.0
    nu = ctrl_in.shape[1]
    sq = float(0.0)
    for k in range(nu):
      sq += ctrl_in[w, k] * ctrl_in[w, k]
    t[3] = sq / float(nu)
    nlimit = float(0.0)
    for j in range(joint_qposadr.shape[0]):
      if wp.abs(joint_relative_pos(qpos_in[w, joint_qposadr[j]], joint_lower[j], joint_upper[j])) > 0.99:
        nlimit += 1.0
    t[4] = nlimit
  b = behaviour_in[w]
  nterm = term_sum_out.shape[1]
  r = float(0.0)
  for k in range(nterm):
    r += weights[b, k] * t[k]
  track_out[w] = now
  if not wp.isfinite(r):
    return
  return_out[w] = return_out[w] + r
  for k in range(nterm):
    term_sum_out[w, k] = term_sum_out[w, k] + t[k]
