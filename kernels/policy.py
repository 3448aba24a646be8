"""Policy forward pass: one hidden layer, per-world parameters, as the study's evonet.

Parameter layout (warpevo's; ``warpevo.network`` converts from the original's genome layout):
``[W1 (nhidden, nin) by hidden neuron, b1 (nhidden), W2 (nout, nhidden) by output neuron, b2 (nout)]``.
The device arrays hold one column per world, ``(nparam, nworld)``, so that neighbouring threads (worlds)
read neighbouring addresses.

Four launches, each one thread per (unit, world), so no thread walks a whole parameter vector (with one
thread per world the latency of ~2·nparam dependent loads dominated the control step). The world is the
fastest launch index: neighbouring threads are neighbouring worlds and read neighbouring parameter columns.
``normalize_inputs`` x = clip((obs − mean)/std, ±5) with the statistics of the world's group (its ES
replication); ``hidden_preactivation`` n = W1·x + b1; ``hidden_activation`` a = tanh(n) (standard,
``ngated == 0``) or, neuro-regulated, a_k = tanh(n_k)·logistic(n_{k+nhidden/2}) for k < ngated and 0
otherwise, ngated read per group (so networks of one shape, standard or gated in either split, share a
batch); ``output_layer`` y = W2·a + b2 plus optional Gaussian action noise, clipped to ±1 (the actuators'
ctrl range) — a non-finite output is passed on as it is, for the termination kernel to catch.
"""

import warp as wp

INPUT_CLIP = wp.constant(5.0)


@wp.kernel
def normalize_inputs(
  # In:
  obs_in: wp.array2d(dtype=float),
  norm_mean_in: wp.array2d(dtype=float),
  norm_std_in: wp.array2d(dtype=float),
  world_group_in: wp.array(dtype=int),
  done_in: wp.array(dtype=int),
  # Out:
  x_out: wp.array2d(dtype=float),
):
  """obs_in (nworld, nin); norm_* (ngroup, nin); x_out (nin, nworld)."""
  i, w = wp.tid()
  if done_in[w] != 0:
    return
  g = world_group_in[w]
  x_out[i, w] = wp.clamp((obs_in[w, i] - norm_mean_in[g, i]) / norm_std_in[g, i], -INPUT_CLIP, INPUT_CLIP)


@wp.kernel
def hidden_preactivation(
  # In:
  params_in: wp.array2d(dtype=float),
  x_in: wp.array2d(dtype=float),
  done_in: wp.array(dtype=int),
  # Out:
  pre_out: wp.array2d(dtype=float),
):
  """params_in (nparam, nworld); x_in (nin, nworld); pre_out (nhidden, nworld)."""
  j, w = wp.tid()
  if done_in[w] != 0:
    return
  nin = x_in.shape[0]
  n = params_in[pre_out.shape[0] * nin + j, w]
  for i in range(nin):
    n += params_in[j * nin + i, w] * x_in[i, w]
  pre_out[j, w] = n


@wp.kernel
def hidden_activation(
  # Model:
  ngated_in: wp.array(dtype=int),
  # In:
  pre_in: wp.array2d(dtype=float),
  world_group_in: wp.array(dtype=int),
  done_in: wp.array(dtype=int),
  # Out:
  hidden_out: wp.array2d(dtype=float),
):
  """ngated_in (ngroup,); pre_in, hidden_out (nhidden, nworld): unit j is gated by unit j + nhidden/2."""
  j, w = wp.tid()
  if done_in[w] != 0:
    return
  ngated = ngated_in[world_group_in[w]]
  a = wp.tanh(pre_in[j, w])
  if ngated > 0:
    a = 0.0
    if j < ngated:
      a = wp.tanh(pre_in[j, w]) / (1.0 + wp.exp(-pre_in[j + pre_in.shape[0] / 2, w]))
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
  y = params_in[w2 + nout * nhidden + o, w]
  for j in range(nhidden):
    y += params_in[w2 + o * nhidden + j, w] * hidden_in[j, w]
  if noise_std > 0.0:
    rng = wp.rand_init(noise_seed_in[w], length_in[w] * nout)
    z = float(0.0)
    for _ in range(o + 1):
      z = wp.randn(rng)
    y += noise_std * z
  ctrl_out[w, o] = wp.where(wp.isfinite(y), wp.clamp(y, -1.0, 1.0), y)
