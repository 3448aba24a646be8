"""Reset: actuated joints uniform(−noise, noise) around qpos0, zero velocity, per-world seeds.

An inactive world (``active_in[w] == 0``) starts finished and parked: a batch masks the worlds it has no
episode for at the cost of their (contact-free) physics only.
"""

import warp as wp

from .reward import track_state
from .torso import torso_pos


@wp.kernel
def reset_worlds(
  # Model:
  root_kind: int,
  root_offset: wp.vec3,
  z_initial: float,
  target: wp.vec2,
  reset_noise: float,
  qpos0: wp.array(dtype=float),
  joint_qposadr: wp.array(dtype=int),
  park_qpos: wp.array(dtype=float),
  # In:
  reset_seed_in: wp.array(dtype=int),
  active_in: wp.array(dtype=int),
  # Data out:
  qpos_out: wp.array2d(dtype=float),
  qvel_out: wp.array2d(dtype=float),
  # Out:
  track_out: wp.array(dtype=wp.vec4),
  done_out: wp.array(dtype=int),
  ndone_out: wp.array(dtype=int),
):
  """The draw for world w depends on reset_seed_in[w] alone, so the host fixes (seed, world, episode)."""
  w = wp.tid()
  for i in range(qvel_out.shape[1]):
    qvel_out[w, i] = 0.0
  if active_in[w] == 0:
    for i in range(qpos_out.shape[1]):
      qpos_out[w, i] = park_qpos[i]
    done_out[w] = 1
    wp.atomic_add(ndone_out, 0, 1)
    return
  rng = wp.rand_init(reset_seed_in[w])
  for i in range(qpos_out.shape[1]):
    qpos_out[w, i] = qpos0[i]
  for j in range(joint_qposadr.shape[0]):
    qpos_out[w, joint_qposadr[j]] = qpos0[joint_qposadr[j]] + wp.randf(rng, -reset_noise, reset_noise)
  track_out[w] = track_state(torso_pos(root_kind, root_offset, qpos_out, w), z_initial, target)
