"""Policy forward pass: one hidden layer, per-world parameter rows, as the study's evonet.

Parameter layout (warpevo's; ``warpevo.network`` converts from the original's genome layout):
``[W1 (nhidden, nin) by hidden neuron, b1 (nhidden), W2 (nout, nhidden) by output neuron, b2 (nout)]``.
The device arrays hold one column per world, ``(nparam, nworld)``, so that neighbouring threads (worlds)
read neighbouring addresses.
Inputs are normalised ``clip((obs − mean)/std, ±5)`` with the statistics of the world's group (its ES
replication). Hidden units: ``tanh(n)`` (standard, ``ngated == 0``) or, neuro-regulated,
``a_k = tanh(n_k)·logistic(n_{k+nhidden/2})`` for ``k < ngated`` and ``a_k = 0`` otherwise. Outputs are
linear, plus optional Gaussian action noise, then clipped to ±1 (the actuators' ctrl range); a non-finite
output is passed on as it is, for the termination kernel to catch.
"""

import warp as wp

INPUT_CLIP = wp.constant(5.0)


@wp.kernel
def policy_forward(
  # Model:
  nhidden: int,
  ngated: int,
  noise_std: float,
  # In:
  params_in: wp.array2d(dtype=float),
  obs_in: wp.array2d(dtype=float),
  norm_mean_in: wp.array2d(dtype=float),
  norm_std_in: wp.array2d(dtype=float),
  world_group_in: wp.array(dtype=int),
  noise_seed_in: wp.array(dtype=int),
  length_in: wp.array(dtype=int),
  done_in: wp.array(dtype=int),
  # Out:
  x_out: wp.array2d(dtype=float),
  hidden_out: wp.array2d(dtype=float),
  ctrl_out: wp.array2d(dtype=float),
):
  """params_in (nparam, nworld); obs_in (nworld, nin); norm_* (ngroup, nin); x_out: normalised inputs
  (nin, nworld); hidden_out (nhidden, nworld); ctrl_out (nworld, nout). Noise is drawn from
  (noise_seed[w], step): deterministic per world and step."""
  w = wp.tid()
  if done_in[w] != 0:
    return
  nin = obs_in.shape[1]
  nout = ctrl_out.shape[1]
  g = world_group_in[w]
  b1 = nhidden * nin
  w2 = b1 + nhidden
  b2 = w2 + nout * nhidden
  half = nhidden / 2
  for i in range(nin):
    x_out[i, w] = wp.clamp((obs_in[w, i] - norm_mean_in[g, i]) / norm_std_in[g, i], -INPUT_CLIP, INPUT_CLIP)
  for j in range(nhidden):
    n = params_in[b1 + j, w]
    for i in range(nin):
      n += params_in[j * nin + i, w] * x_out[i, w]
    hidden_out[j, w] = n
  # In place: unit j reads its gate j + nhidden/2 before that unit is overwritten.
  for j in range(nhidden):
    n = hidden_out[j, w]
    a = wp.tanh(n)
    if ngated > 0:
      a = 0.0
      if j < ngated:
        a = wp.tanh(n) / (1.0 + wp.exp(-hidden_out[j + half, w]))
    hidden_out[j, w] = a
  rng = wp.rand_init(noise_seed_in[w], length_in[w] * nout)
  for o in range(nout):
    y = params_in[b2 + o, w]
    for j in range(nhidden):
      y += params_in[w2 + o * nhidden + j, w] * hidden_out[j, w]
    if noise_std > 0.0:
      y += noise_std * wp.randn(rng)
    # A non-finite output stays non-finite (clamp would hide it) so the termination kernel ends the episode.
    ctrl_out[w, o] = wp.where(wp.isfinite(y), wp.clamp(y, -1.0, 1.0), y)
