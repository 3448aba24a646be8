"""Feet contacts: which feet touch the floor, from MJWarp's contact list (one thread per contact slot)."""

import warp as wp


@wp.kernel
def feet_contact(
  # Model:
  floor_geom: int,
  geom_foot: wp.array(dtype=int),
  # Data in:
  nacon_in: wp.array(dtype=int),
  contact_geom_in: wp.array(dtype=wp.vec2i),
  contact_worldid_in: wp.array(dtype=int),
  # In:
  done_in: wp.array(dtype=int),
  # Out:
  feet_contact_out: wp.array2d(dtype=float),
):
  """geom_foot (ngeom,): foot index of a geom or -1; feet_contact_out (nworld, nfeet) must be zeroed before."""
  c = wp.tid()
  if c >= nacon_in[0]:
    return
  w = contact_worldid_in[c]
  if done_in[w] != 0:
    return
  g = contact_geom_in[c]
  other = int(-1)
  if g[0] == floor_geom:
    other = g[1]
  elif g[1] == floor_geom:
    other = g[0]
  if other < 0:
    return
  foot = geom_foot[other]
  if foot >= 0:
    feet_contact_out[w, foot] = 1.0
