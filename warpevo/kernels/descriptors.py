"""Behaviour descriptors: what the torso did during an episode, accumulated every control step on the device.

A reward says how much, a descriptor says what: where the robot went, how high it rose, how often it left
the ground. ``descriptor_out`` (nworld, NDESC) holds per world, by column:

- START_X, START_Y, START_Z: the torso's position at the reset (m).
- LAST_X, LAST_Y: its (x, y) after the last live step; net displacement = last − start.
- PATH: distance travelled along the torso's (x, y) path (m), step by step.
- HEIGHT_SUM, HEIGHT_MAX: Σ and max over live steps of the torso's height above its start (m).
- HOPS: flight phases: steps on which no foot touches the floor after a step on which one did.
- TILT_SUM: Σ |pitch| (planar root: the Hopper's sagittal lean) or |roll| (free root: the Ant's sideways
  tilt) over live steps (rad).
- YAW: the torso's yaw after the last live step (rad).
- GROUNDED: 1 if a foot touched the floor on the previous live step (the state HOPS counts from).

The host (``warpevo.descriptors``) turns the sums into means over the episode's length.
"""

import warp as wp

from .torso import ROOT_PLANAR, torso_pos, torso_rpy

START_X = wp.constant(0)
START_Y = wp.constant(1)
START_Z = wp.constant(2)
LAST_X = wp.constant(3)
LAST_Y = wp.constant(4)
PATH = wp.constant(5)
HEIGHT_SUM = wp.constant(6)
HEIGHT_MAX = wp.constant(7)
HOPS = wp.constant(8)
TILT_SUM = wp.constant(9)
YAW = wp.constant(10)
GROUNDED = wp.constant(11)
NDESC = 12


@wp.func
def start_descriptors(pos: wp.vec3, w: int, descriptor_out: wp.array2d(dtype=float)):
  """A new episode's row: the start position, everything else zero (a robot starts standing: grounded)."""
  for k in range(NDESC):
    descriptor_out[w, k] = 0.0
  descriptor_out[w, START_X] = pos[0]
  descriptor_out[w, START_Y] = pos[1]
  descriptor_out[w, START_Z] = pos[2]
  descriptor_out[w, LAST_X] = pos[0]
  descriptor_out[w, LAST_Y] = pos[1]
  descriptor_out[w, GROUNDED] = 1.0


@wp.func
def describe(
  # Model:
  root_kind: int,
  root_offset: wp.vec3,
  # Data in:
  qpos_in: wp.array2d(dtype=float),
  # In:
  feet_contact_in: wp.array2d(dtype=float),
  w: int,
  # Out:
  descriptor_out: wp.array2d(dtype=float),
):
  """One live step of world w, on the state after the physics (before termination parks a finished world);
  feet_contact_in (nworld, nfeet) is the contact set the step's observation saw."""
  pos = torso_pos(root_kind, root_offset, qpos_in, w)
  rpy = torso_rpy(root_kind, qpos_in, w)
  dx = pos[0] - descriptor_out[w, LAST_X]
  dy = pos[1] - descriptor_out[w, LAST_Y]
  descriptor_out[w, PATH] = descriptor_out[w, PATH] + wp.sqrt(dx * dx + dy * dy)
  descriptor_out[w, LAST_X] = pos[0]
  descriptor_out[w, LAST_Y] = pos[1]
  height = pos[2] - descriptor_out[w, START_Z]
  descriptor_out[w, HEIGHT_SUM] = descriptor_out[w, HEIGHT_SUM] + height
  descriptor_out[w, HEIGHT_MAX] = wp.max(descriptor_out[w, HEIGHT_MAX], height)
  tilt = wp.abs(rpy[1])
  if root_kind != ROOT_PLANAR:
    tilt = wp.abs(rpy[0])
  descriptor_out[w, TILT_SUM] = descriptor_out[w, TILT_SUM] + tilt
  descriptor_out[w, YAW] = rpy[2]
  grounded = float(0.0)
  for f in range(feet_contact_in.shape[1]):
    grounded = wp.max(grounded, feet_contact_in[w, f])
  if grounded == 0.0 and descriptor_out[w, GROUNDED] != 0.0:
    descriptor_out[w, HOPS] = descriptor_out[w, HOPS] + 1.0
  descriptor_out[w, GROUNDED] = grounded
