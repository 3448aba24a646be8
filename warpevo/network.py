"""The policy network's shape, parameter layout, initialisation and a numpy reference forward pass.

warpevo's parameter vector (what the ES evolves and ``kernels.policy`` reads):
``[W1 (nhidden, nin) by hidden neuron, b1 (nhidden), W2 (nout, nhidden) by output neuron, b2 (nout)]``.
The study's evonet stored ``[b1, b2, W1 by receiving neuron, W2 by receiving neuron]``;
``from_original``/``to_original`` convert. Initialisation as evonet's: each neuron's incoming weight row
~ N(0, 1) scaled to L2 norm 1.0 (hidden) and 0.01 (output), biases 0.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from .config import NetworkConfig

INPUT_CLIP = 5.0  # normalised inputs are clipped to ±INPUT_CLIP (kernels.policy's constant is this)


@dataclasses.dataclass(frozen=True)
class NetworkSpec:
  nin: int
  nhidden: int
  nout: int
  ngated: int  # hidden units that reach the outputs gated; 0 for the standard network

  @staticmethod
  def build(cfg: NetworkConfig, nin: int, nout: int) -> NetworkSpec:
    """Gated units: nhidden/2 (``paper``) or (nin + nhidden)/2 − nin (``reference_code``, the study's code,
    which let only 16 of 50 Hopper and 35 of 100 Ant units reach the motors). Unit k is gated by unit
    k + nhidden/2."""
    ngated = 0
    if cfg.type == "gated":
      ngated = cfg.hidden // 2 if cfg.split == "paper" else (nin + cfg.hidden) // 2 - nin
      if ngated <= 0:
        raise ValueError(f"network.split={cfg.split} leaves no gated unit for nin={nin}, hidden={cfg.hidden}")
    return NetworkSpec(nin=nin, nhidden=cfg.hidden, nout=nout, ngated=ngated)

  @property
  def nparam(self) -> int:
    return self.nhidden * self.nin + self.nhidden + self.nout * self.nhidden + self.nout

  def unpack(self, theta: np.ndarray):
    """(W1, b1, W2, b2) views of one parameter vector (or of the last axis of a batch)."""
    i, h, o = self.nin, self.nhidden, self.nout
    s1, s2, s3 = h * i, h * i + h, h * i + h + o * h
    lead = theta.shape[:-1]
    return (
      theta[..., :s1].reshape(*lead, h, i),
      theta[..., s1:s2],
      theta[..., s2:s3].reshape(*lead, o, h),
      theta[..., s3:],
    )

  def init(self, rng: np.random.Generator, norm_hidden: float = 1.0, norm_out: float = 0.01) -> np.ndarray:
    theta = np.zeros(self.nparam)
    w1, _, w2, _ = self.unpack(theta)
    for w, norm in ((w1, norm_hidden), (w2, norm_out)):
      rows = rng.standard_normal(w.shape)
      w[...] = rows * (norm / np.linalg.norm(rows, axis=1, keepdims=True))
    return theta

  def from_original(self, genome: np.ndarray) -> np.ndarray:
    """warpevo vector from the study's evonet genome ``[b1, b2, W1 rows, W2 rows]``."""
    i, h, o = self.nin, self.nhidden, self.nout
    b1, b2 = genome[:h], genome[h : h + o]
    w1 = genome[h + o : h + o + h * i]
    w2 = genome[h + o + h * i :]
    if w2.size != o * h:
      raise ValueError(f"genome has {genome.size} parameters; this network needs {self.nparam}")
    return np.concatenate([w1, b1, w2, b2])

  def to_original(self, theta: np.ndarray) -> np.ndarray:
    w1, b1, w2, b2 = self.unpack(theta)
    return np.concatenate([b1, b2, w1.ravel(), w2.ravel()])

  def hidden(self, theta: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Hidden activations for normalised inputs x (..., nin) (numpy reference of kernels.policy)."""
    w1, b1, _, _ = self.unpack(theta)
    n = np.einsum("...hi,...i->...h", w1, x) + b1
    if self.ngated == 0:
      return np.tanh(n)
    half = self.nhidden // 2
    a = np.zeros_like(n)
    k = self.ngated
    a[..., :k] = np.tanh(n[..., :k]) / (1.0 + np.exp(-n[..., half : half + k]))
    return a

  def forward(self, theta: np.ndarray, obs: np.ndarray, mean: np.ndarray, std: np.ndarray) -> np.ndarray:
    """Actions clip(W2·a + b2, ±1) for raw observations (noise-free reference of kernels.policy)."""
    x = np.clip((obs - mean) / std, -INPUT_CLIP, INPUT_CLIP)
    _, _, w2, b2 = self.unpack(theta)
    y = np.einsum("...oh,...h->...o", w2, self.hidden(theta, x)) + b2
    return np.clip(y, -1.0, 1.0)
