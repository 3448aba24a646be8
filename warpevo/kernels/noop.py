"""A kernel that does nothing: what one launch costs by itself (tools/bench.py's launch floor)."""

import warp as wp


@wp.kernel
def noop(flag_in: wp.array(dtype=int)):
  """Reads one flag and writes nothing: a launch with no work (an empty body could be compiled away)."""
  w = wp.tid()
  if flag_in[w] > 1:
    return
