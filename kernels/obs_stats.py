"""Observation statistics for the ES normaliser: per-world sums and sums of squares of raw observations."""

import warp as wp


@wp.kernel
def accumulate_obs(
  # In:
  obs_in: wp.array2d(dtype=float),
  collect_in: wp.array(dtype=int),
  done_in: wp.array(dtype=int),
  # Out:
  obs_sum_out: wp.array2d(dtype=wp.float64),
  obs_sumsq_out: wp.array2d(dtype=wp.float64),
  obs_count_out: wp.array(dtype=int),
):
  """Adds the observation each live, collecting world is about to act on. obs_sum/sumsq (nworld, nobs)."""
  w = wp.tid()
  if done_in[w] != 0 or collect_in[w] == 0:
    return
  for i in range(obs_in.shape[1]):
    x = wp.float64(obs_in[w, i])
    obs_sum_out[w, i] = obs_sum_out[w, i] + x
    obs_sumsq_out[w, i] = obs_sumsq_out[w, i] + x * x
  obs_count_out[w] = obs_count_out[w] + 1
