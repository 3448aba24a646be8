"""Policy forward pass: one hidden layer, per-world parameters, as the study's evonet.

Parameter layout (warpevo's; ``warpevo.network`` converts from the original's genome layout):
``[W1 (nhidden, nin) by hidden neuron, b1 (nhidden), W2 (nout, nhidden) by output neuron, b2 (nout)]``.
The device arrays hold one column per world, ``(nparam, nworld)``, so that neighbouring threads (worlds)
read neighbouring addresses.

Three launches, each one thread per (unit, world) or (unit pair, world), so no thread walks a whole
parameter vector (with one thread per world the latency of ~2·nparam dependent loads dominated the control
step). The world is the fastest launch index: neighbouring threads are neighbouring worlds and read
neighbouring parameter columns. Dot products issue their loads four terms at a time (``column_dot``) so
that the loads' latencies overlap, and add the terms in index order, as the numpy reference does.
``normalize_inputs`` x = clip((obs − mean)/std, ±5) with the statistics of the world's group (its ES
replication), and the raw observation added to the normaliser's sums; ``hidden_layer`` n = W1·x + b1 for units j and j + nhidden/2 in one thread, then a = tanh(n)
(standard, ``ngated == 0``) or, neuro-regulated, a_k = tanh(n_k)·logistic(n_{k+nhidden/2}) for k < ngated
and 0 otherwise, ngated read per group (so networks of one shape, standard or gated in either split, share
a batch); ``output_layer`` y = W2·a + b2 plus optional Gaussian action noise, clipped to ±1 (the actuators'
ctrl range) — a non-finite output is passed on as it is, for the termination to catch.
"""

import warp as wp

from .. import network

INPUT_CLIP = wp.constant(network.INPUT_CLIP)


@wp.kernel
def normalize_inputs(
  # In:
  obs_in: wp.array2d(dtype=float),
  norm_mean_in: wp.array2d(dtype=float),
  norm_std_in: wp.array2d(dtype=float),
  world_group_in: wp.array(dtype=int),
  collect_in: wp.array(dtype=int),
  done_in: wp.array(dtype=int),
  # Out:
  x_out: wp.array2d(dtype=float),
  obs_sum_out: wp.array2d(dtype=wp.float64),
  obs_sumsq_out: wp.array2d(dtype=wp.float64),
  obs_count_out: wp.array(dtype=int),
):
  """obs_in (nworld, nin); norm_* (ngroup, nin); x_out (nin, nworld); obs_sum/sumsq_out (nworld, nin).
  A collecting world also adds the raw observation it acts on to the sums the ES normaliser is updated
  from (in the same launch, as both read the observation)."""
  i, w = wp.tid()
  if done_in[w] != 0:
    return
  g = world_group_in[w]
  obs = obs_in[w, i]
  x_out[i, w] = wp.clamp((obs - norm_mean_in[g, i]) / norm_std_in[g, i], -INPUT_CLIP, INPUT_CLIP)
  if collect_in[w] == 0:
    return
  x = wp.float64(obs)
  obs_sum_out[w, i] = obs_sum_out[w, i] + x
  obs_sumsq_out[w, i] = obs_sumsq_out[w, i] + x * x
  if i == 0:
    obs_count_out[w] = obs_count_out[w] + 1


@wp.func
def column_dot(
  start: float,
  params: wp.array2d(dtype=float),
  row: int,
  vec: wp.array2d(dtype=float),
  w: int,
) -> float:
  """start + Σ_i params[row + i, w]·vec[i, w] over vec's rows, added in index order; four terms' loads are
  issued before their products are added, so one term's load latency does not wait on the last one's."""
  n = vec.shape[0]
  s = float(start)
  i = int(0)
  while i + 4 <= n:
    p0, p1, p2, p3 = params[row + i, w], params[row + i + 1, w], params[row + i + 2, w], params[row + i + 3, w]
    v0, v1, v2, v3 = vec[i, w], vec[i + 1, w], vec[i + 2, w], vec[i + 3, w]
    s += p0 * v0
    s += p1 * v1
    s += p2 * v2
    s += p3 * v3
    i += 4
  while i < n:
    s += params[row + i, w] * vec[i, w]
    i += 1
  return s


@wp.kernel
def hidden_layer(
  # Model:
  ngated_in: wp.array(dtype=int),
  # In:
  params_in: wp.array2d(dtype=float),
  x_in: wp.array2d(dtype=float),
  world_group_in: wp.array(dtype=int),
  done_in: wp.array(dtype=int),
  # Out:
  hidden_out: wp.array2d(dtype=float),
):
  """ngated_in (ngroup,); params_in (nparam, nworld); x_in (nin, nworld); hidden_out (nhidden, nworld).
  Thread j (of nhidden − nhidden/2) computes unit j + nhidden/2 and, for j < nhidden/2, unit j, which it
  gates by the other."""
  j, w = wp.tid()
  if done_in[w] != 0:
    return
  nin = x_in.shape[0]
  nhidden = hidden_out.shape[0]
  half = nhidden / 2
  bias = nhidden * nin
  hi = j + half
  n_hi = column_dot(params_in[bias + hi, w], params_in, hi * nin, x_in, w)
  ngated = ngated_in[world_group_in[w]]
  if ngated > 0:
    hidden_out[hi, w] = 0.0
  else:
    hidden_out[hi, w] = wp.tanh(n_hi)
  if j >= half:
    return
  n_lo = column_dot(params_in[bias + j, w], params_in, j * nin, x_in, w)
  a = wp.tanh(n_lo)
  if ngated > 0:
    a = 0.0
    if j < ngated:
      a = wp.tanh(n_lo) / (1.0 + wp.exp(-n_hi))
  hidden_out[j, w] = a


@wp.kernel
def output_layer(
  # Model:
  nin: int,
  noise_std: float,
  # In:
  params_in: wp.array2d(dtype=float),
  hidden_in: wp.array2d(dtype=float),
  noise_seed_in: wp.array(dtype=int),
  length_in: wp.array(dtype=int),
  done_in: wp.array(dtype=int),
  # Out:
  ctrl_out: wp.array2d(dtype=float),
):
  """hidden_in (nhidden, nworld); ctrl_out (nworld, nout). The noise of output o at step t is the (o+1)-th
  normal draw of the stream (noise_seed[w], t·nout): deterministic per world and step, and the same draws
  as one thread per world taking them in output order."""
  o, w = wp.tid()
  if done_in[w] != 0:
    return
  nhidden = hidden_in.shape[0]
  nout = ctrl_out.shape[1]
  w2 = nhidden * nin + nhidden
  y = column_dot(params_in[w2 + nout * nhidden + o, w], params_in, w2 + o * nhidden, hidden_in, w)
  if noise_std > 0.0:
    rng = wp.rand_init(noise_seed_in[w], length_in[w] * nout)
    z = float(0.0)
    for _ in range(o + 1):
      z = wp.randn(rng)
    y += noise_std * z
  ctrl_out[w, o] = wp.where(wp.isfinite(y), wp.clamp(y, -1.0, 1.0), y)
