"""Reset: actuated joints uniform(−noise, noise) around qpos0, zero velocity, per-world seeds.

Only the worlds with ``reset_in[w] != 0`` start a new episode (their accumulators cleared); the others run
on untouched, so replications can start their generations at different times in one batch. An inactive
world (``active_in[w] == 0``) starts finished and parked: a batch masks the worlds it has no episode for at
the cost of their (contact-free) physics only. A world that starts an episode is observed at once: its
first observation, which the policy reads before the first physics step.
"""

import warp as wp

from .descriptors import start_descriptors
from .observation import observe_world
from .reward import track_state
from .torso import torso_pos


@wp.kernel
def reset_worlds(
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
  # Model, reset:
  reset_noise: float,
  qpos0: wp.array(dtype=float),
  park_qpos: wp.array(dtype=float),
  # In:
  reset_in: wp.array(dtype=int),
  reset_seed_in: wp.array(dtype=int),
  active_in: wp.array(dtype=int),
  behaviour_in: wp.array(dtype=int),
  # Data out:
  qpos_out: wp.array2d(dtype=float),
  qvel_out: wp.array2d(dtype=float),
  # Out:
  track_out: wp.array(dtype=wp.vec4),
  done_out: wp.array(dtype=int),
  returns_out: wp.array(dtype=float),
  term_sums_out: wp.array2d(dtype=float),
  length_out: wp.array(dtype=int),
  reason_out: wp.array(dtype=int),
  episode_overflow_out: wp.array(dtype=int),
  feet_contact_out: wp.array2d(dtype=float),
  descriptor_out: wp.array2d(dtype=float),
  obs_sum_out: wp.array2d(dtype=wp.float64),
  obs_sumsq_out: wp.array2d(dtype=wp.float64),
  obs_count_out: wp.array(dtype=int),
  obs_out: wp.array2d(dtype=float),
):
  """The draw for world w depends on reset_seed_in[w] alone, so the host fixes (seed, world, episode)."""
  w = wp.tid()
  if reset_in[w] == 0:
    return
  done_out[w] = 0
  returns_out[w] = 0.0
  length_out[w] = 0
  reason_out[w] = 0
  episode_overflow_out[w] = 0
  obs_count_out[w] = 0
  for k in range(term_sums_out.shape[1]):
    term_sums_out[w, k] = 0.0
  for f in range(feet_contact_out.shape[1]):
    feet_contact_out[w, f] = 0.0
  for i in range(obs_sum_out.shape[1]):
    obs_sum_out[w, i] = wp.float64(0.0)
    obs_sumsq_out[w, i] = wp.float64(0.0)
  for i in range(qvel_out.shape[1]):
    qvel_out[w, i] = 0.0
  if active_in[w] == 0:
    for i in range(qpos_out.shape[1]):
      qpos_out[w, i] = park_qpos[i]
    done_out[w] = 1
    return
  rng = wp.rand_init(reset_seed_in[w])
  for i in range(qpos_out.shape[1]):
    qpos_out[w, i] = qpos0[i]
  for j in range(joint_qposadr.shape[0]):
    qpos_out[w, joint_qposadr[j]] = qpos0[joint_qposadr[j]] + wp.randf(rng, -reset_noise, reset_noise)
  pos = torso_pos(root_kind, root_offset, qpos_out, w)
  track_out[w] = track_state(pos, z_initial, target)
  start_descriptors(pos, w, descriptor_out)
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
