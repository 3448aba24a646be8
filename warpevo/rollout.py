"""Batched episodes: nworld policies, each in its own MJWarp world, evaluated for up to max_steps.

One control step is warpevo/step.py's launches (policy, physics, observation, reward, descriptors,
termination, feet contacts), no host sync. ``check_every`` control steps are captured
once as a graph and replayed — a CUDA graph on the GPU, Warp's recorded launch list on the CPU (which
skips Python's per-launch cost: ~16× faster at 45 Hopper worlds, same results bit for bit); between
replays the host reads which worlds are done. ``evaluate`` runs one batch until all are; the trainer
instead restarts a finished slot of worlds (``start``) while the others run on.

On CUDA each rollout has its own stream, and its reads go through pinned host buffers on that stream, so
several rollouts on one GPU run side by side: ``launch`` one chunk on each, then ``wait`` for each (the
trainer's ``streams`` groups). Warp's ``array.numpy()`` copies on the legacy default stream, which waits for
every stream's work, so the rollout does not use it on the GPU.
"""

from __future__ import annotations

import contextlib
import dataclasses
import time

import mujoco_warp as mjw
import numpy as np
import warp as wp

from warpevo.kernels import descriptors
from warpevo.kernels.termination import REASONS

from . import physics
from .config import EnvConfig, PhysicsConfig, RolloutConfig
from .device import resolve as _resolve  # noqa: F401  (importing it configures Warp's logging)
from .envs import EnvSpec
from .envs.layout import EnvLayout
from .network import NetworkSpec
from .step import OVERFLOW_MASK, ControlStep

# The bit MJWarp sets in a world whose line search ran out of ``ls_iterations`` without converging: the step
# then takes the best point found so far, a result inexact but not wrong, so such episodes are counted, not failed.
LS_LIMIT = int(mjw.OverflowType.LS_ITERATIONS)


@dataclasses.dataclass
class RolloutResult:
  """Per-world outcome of one batch of episodes; arrays are (nworld,) unless noted."""

  returns: np.ndarray  # float64; sum of rewards over live steps
  lengths: np.ndarray  # int; live control steps
  reasons: np.ndarray  # int; index into REASONS
  term_sums: np.ndarray  # (nworld, nterm) episode sums of every reward term, unweighted
  overflow: np.ndarray  # int; MJWarp overflow bits of the episode's live steps (masked by OVERFLOW_MASK)
  ls_limit: np.ndarray  # bool; the line search hit physics.ls_iterations at least once in the episode
  descriptors: np.ndarray  # (nworld, NDESC) float64; warpevo/kernels/descriptors.py's per-episode sums (warpevo.descriptors reads them)
  obs_sum: np.ndarray  # (nworld, nobs) float64; sums of the raw observations acted on (collecting worlds)
  obs_sumsq: np.ndarray  # (nworld, nobs) float64
  obs_count: np.ndarray  # int; observations summed

  @property
  def failed(self) -> np.ndarray:
    """Episodes whose return is not to be trusted (non-finite state or a buffer overflow)."""
    return (self.reasons == REASONS.index("nonfinite")) | (self.reasons == REASONS.index("overflow"))


@dataclasses.dataclass
class Timing:
  """Where a rollout's wall time went, summed over its uploads, starts, advances and readbacks (seconds;
  host clock)."""

  upload: float = 0.0  # host → device: the batch's inputs
  episodes: float = 0.0  # resets and control steps, each until the host has read which worlds are done
  readback: float = 0.0  # device → host: the results
  control_steps: int = 0  # control steps launched (all worlds at once)


@dataclasses.dataclass
class Trajectory:
  """Per control step, lists of (nworld, …) arrays: the observation acted on, which worlds were live, the
  controls applied and the qpos after the physics (before a finished world is parked)."""

  obs: list = dataclasses.field(default_factory=list)
  live: list = dataclasses.field(default_factory=list)
  ctrl: list = dataclasses.field(default_factory=list)
  qpos: list = dataclasses.field(default_factory=list)

  def world(self, w: int) -> dict[str, np.ndarray]:
    """World w's live steps: obs (T, nobs), ctrl (T, nu), qpos (T, nq)."""
    live = np.array([m[w] for m in self.live], dtype=bool)
    return {k: np.array([a[w] for a in getattr(self, k)])[live] for k in ("obs", "ctrl", "qpos")}


@dataclasses.dataclass(frozen=True)
class Sizes:
  """The dimensions the rollout's device arrays are declared in (DeviceArrays)."""

  nworld: int
  ngroup: int  # world groups: replications, each with its own normaliser and gated-unit count
  nparam: int
  nobs: int
  nhidden: int
  nfeet: int  # at least 1
  nterms: int  # reward terms


def _array(shape: tuple[str, ...], dtype, what: str = ""):
  """A DeviceArrays field: its shape in Sizes' names, its dtype and what it holds."""
  return dataclasses.field(metadata={"shape": shape, "dtype": dtype, "what": what})


@dataclasses.dataclass
class DeviceArrays:
  """The rollout's per-world state and inputs on the device, each shape declared once (in Sizes' names)."""

  params: wp.array = _array(("nparam", "nworld"), wp.float32, "a column per world: coalesced reads")
  obs: wp.array = _array(("nworld", "nobs"), wp.float32, "the observation the policy reads next")
  x: wp.array = _array(("nobs", "nworld"), wp.float32, "the normalised, clipped inputs, a column per world")
  hidden: wp.array = _array(("nhidden", "nworld"), wp.float32, "hidden activations (gated units: gate × activation)")
  norm_mean: wp.array = _array(("ngroup", "nobs"), wp.float32, "each group's normaliser")
  norm_std: wp.array = _array(("ngroup", "nobs"), wp.float32)
  world_group: wp.array = _array(("nworld",), wp.int32)
  ngated: wp.array = _array(("ngroup",), wp.int32, "each group's gated hidden units")
  behaviour: wp.array = _array(("nworld",), wp.int32, "commanded behaviour, 0 or 1")
  reset_seed: wp.array = _array(("nworld",), wp.int32)
  noise_seed: wp.array = _array(("nworld",), wp.int32)
  collect: wp.array = _array(("nworld",), wp.int32, "1: this episode's observations feed the normaliser")
  active: wp.array = _array(("nworld",), wp.int32, "0: the world runs no episode")
  feet: wp.array = _array(("nworld", "nfeet"), wp.float32, "foot contacts, observed")
  descriptors: wp.array = _array(("nworld", "ndesc"), wp.float32, "behaviour descriptors' running sums")
  track: wp.array = _array(("nworld",), wp.vec4, "what the progress reward tracks (kernels.reward.track_state)")
  returns: wp.array = _array(("nworld",), wp.float32)
  term_sums: wp.array = _array(("nworld", "nterms"), wp.float32)
  lengths: wp.array = _array(("nworld",), wp.int32)
  reasons: wp.array = _array(("nworld",), wp.int32, "why the episode ended (REASONS)")
  episode_overflow: wp.array = _array(("nworld",), wp.int32, "d.overflow as the episode ended")
  done: wp.array = _array(("nworld",), wp.int32)
  reset_mask: wp.array = _array(("nworld",), wp.int32)
  obs_sum: wp.array = _array(("nworld", "nobs"), wp.float64, "the episode's Σ obs, for the normaliser")
  obs_sumsq: wp.array = _array(("nworld", "nobs"), wp.float64)
  obs_count: wp.array = _array(("nworld",), wp.int32)

  @staticmethod
  def zeros(sizes: Sizes) -> DeviceArrays:
    dims = {**dataclasses.asdict(sizes), "ndesc": descriptors.NDESC}
    return DeviceArrays(**{f.name: wp.zeros(tuple(dims[d] for d in f.metadata["shape"]), dtype=f.metadata["dtype"]) for f in dataclasses.fields(DeviceArrays)})


@dataclasses.dataclass
class ModelArrays:
  """What the kernels read of the robot and its reward, constant for the rollout's life."""

  weights: wp.array  # (BEHAVIOURS, nterms) reward term weights
  term_kind: wp.array  # (nterms,) index into envs.TERM_KINDS
  term_angle: wp.array  # (nterms,) heading terms' directions (rad)
  foot_fatal: wp.array  # (nfeet,) 1 where a foot's floor contact is a fall
  qpos0: wp.array  # (nq,) the model's reference pose
  park_qpos: wp.array  # (nq,) where a finished world waits
  joint_qposadr: wp.array  # (nact,)
  joint_dofadr: wp.array  # (nact,)
  joint_lower: wp.array  # (nact,)
  joint_upper: wp.array  # (nact,)
  geom_foot: wp.array  # (ngeom,) which foot a geom belongs to, −1 for none

  @staticmethod
  def of(env: EnvSpec, layout: EnvLayout, mjm, weights: np.ndarray) -> ModelArrays:
    f32, i32 = wp.float32, wp.int32
    return ModelArrays(
      wp.array(weights.astype(np.float32), dtype=f32),
      wp.array(np.array(env.term_kinds, np.int32), dtype=i32),
      wp.array(np.array(env.term_angles, np.float32), dtype=f32),
      wp.array(layout.foot_fatal, dtype=i32),
      wp.array(mjm.qpos0.astype(np.float32), dtype=f32),
      wp.array(layout.park_qpos, dtype=f32),
      wp.array(layout.joint_qposadr, dtype=i32),
      wp.array(layout.joint_dofadr, dtype=i32),
      wp.array(layout.joint_lower, dtype=f32),
      wp.array(layout.joint_upper, dtype=f32),
      wp.array(layout.geom_foot, dtype=i32),
    )


class Rollout:
  """Evaluates nworld parameter rows at once on one device; reusable across generations."""

  def __init__(
    self,
    env: EnvSpec,
    env_cfg: EnvConfig,
    physics_cfg: PhysicsConfig,
    net: NetworkSpec,
    nworld: int,
    device: str,
    rollout_cfg: RolloutConfig | None = None,
    ngroup: int = 1,
    nconmax: int | None = None,
    group_ngated: np.ndarray | None = None,
  ):
    """``group_ngated`` (ngroup,): each world group's gated hidden units, for groups whose networks differ
    only in that (net's shape, standard or gated in either split); net.ngated for all by default."""
    self.env, self.env_cfg, self.net = env, env_cfg, net
    self.nworld, self.ngroup, self.device = nworld, ngroup, device
    self.rollout_cfg = rollout_cfg or RolloutConfig()
    self.mjm = physics.load_model(env, physics_cfg, lights=False)  # the model MJWarp steps; rendering loads its own
    self.layout = EnvLayout.read(env, self.mjm, physics_cfg.substeps)
    if net.nin != self.layout.nobs or net.nout != self.layout.nact:
      raise ValueError(f"network {net.nin}→{net.nout} does not fit {env.name} ({self.layout.nobs} obs, {self.layout.nact} actions)")
    self.weights = env.weights(self.layout.dt)
    ncon, njmax = physics.contact_capacity(self.mjm)
    self.nconmax = ncon if nconmax is None else nconmax
    L, n = self.layout, nworld
    with wp.ScopedDevice(device):
      self.m = mjw.put_model(self.mjm)
      self.m.opt.warn_overflow = 0  # overflows are read per world from d.overflow, not printed
      self.d = mjw.make_data(self.mjm, nworld=n, nconmax=self.nconmax, njmax=njmax)
      ngated = np.full(ngroup, net.ngated) if group_ngated is None else np.asarray(group_ngated)
      if ngated.shape != (ngroup,):
        raise ValueError(f"group_ngated has shape {ngated.shape}; expected {(ngroup,)}")
      sizes = Sizes(n, ngroup, net.nparam, L.nobs, net.nhidden, max(L.nfeet, 1), len(env.terms))
      self.arrays = DeviceArrays.zeros(sizes)
      self.arrays.norm_std.fill_(1.0)
      self.arrays.ngated.assign(ngated.astype(np.int32))
      self.consts = ModelArrays.of(env, L, self.mjm, self.weights)
    self.step = ControlStep(env, env_cfg, L, net, physics_cfg.substeps, self.m, self.d, self.arrays, self.consts, device)
    self.chunk = min(self.rollout_cfg.check_every, env_cfg.max_steps)
    self.use_graph = self.rollout_cfg.graph
    self._graph = None
    self.timing = Timing()
    self.stream = wp.Stream(device) if wp.get_device(device).is_cuda else None
    self._host: dict[int, wp.array] = {}  # pinned host buffers of the arrays read back, by device pointer
    wp.synchronize_device(device)  # the set-up ran on the default stream; from here on self.stream

  @contextlib.contextmanager
  def _on_device(self):
    """Launches and copies go to this rollout's device and stream."""
    with wp.ScopedDevice(self.device), wp.ScopedStream(self.stream, sync_enter=False):
      yield

  def read(self, *arrays: wp.array) -> list[np.ndarray]:
    """Host copies of device arrays, read on this rollout's stream only (the other streams run on)."""
    if self.stream is None:
      return [a.numpy().copy() for a in arrays]  # copies: on the CPU .numpy() is a view
    bufs = []
    for a in arrays:
      if a.ptr not in self._host:
        self._host[a.ptr] = wp.empty(a.shape, dtype=a.dtype, device="cpu", pinned=True)
      bufs.append(self._host[a.ptr])
      wp.copy(bufs[-1], a, stream=self.stream)
    wp.synchronize_stream(self.stream)
    return [b.numpy().copy() for b in bufs]

  def _chunk(self) -> None:
    for _ in range(self.chunk):
      self.step.run()

  def _run_chunk(self) -> None:
    with self._on_device():
      if not self.use_graph:
        self._chunk()
        return
      if self._graph is None:
        with wp.ScopedCapture() as capture:
          self._chunk()
        self._graph = capture.graph
      assert self._graph is not None
      wp.capture_launch(self._graph)

  # -- the public call ----------------------------------------------------------------------------
  def reset(self, *args, **kwargs) -> None:
    """Uploads the inputs of one batch of episodes (arguments as ``upload``) and starts an episode in
    every world."""
    self.upload(*args, **kwargs)
    self.start()

  def start(self, worlds: np.ndarray | None = None) -> None:
    """Starts a new episode, with the inputs uploaded last, in the worlds marked in ``worlds`` ((nworld,)
    bool; all when None); the other worlds' episodes go on untouched."""
    t0 = time.perf_counter()
    with self._on_device():
      if worlds is None:
        self.arrays.reset_mask.fill_(1)
      else:
        self.arrays.reset_mask.assign(np.asarray(worlds, dtype=np.int32))
      self.step.reset()
    self.timing.episodes += time.perf_counter() - t0

  def advance(self) -> np.ndarray:
    """Runs ``check_every`` control steps of every world (finished worlds stay frozen); returns which
    worlds' episodes have ended ((nworld,) bool: the one read back per check)."""
    self.launch()
    return self.wait()

  def launch(self) -> None:
    """Starts ``check_every`` control steps of every world without waiting for them (on CUDA)."""
    t0 = time.perf_counter()
    self._run_chunk()
    self.timing.episodes += time.perf_counter() - t0
    self.timing.control_steps += self.chunk

  def wait(self) -> np.ndarray:
    """Waits for the steps launched last; returns which worlds' episodes have ended."""
    t0 = time.perf_counter()
    done = self.done_worlds()
    self.timing.episodes += time.perf_counter() - t0
    return done

  def done_worlds(self) -> np.ndarray:
    """(nworld,) bool: which worlds' episodes have ended."""
    return self.read(self.arrays.done)[0] != 0

  def results(self) -> RolloutResult:
    """The current per-world outcomes (a finished world's are final)."""
    t0 = time.perf_counter()
    returns, lengths, reasons, term_sums, overflow, obs_sum, obs_sumsq, obs_count, desc = self.read(
      self.arrays.returns,
      self.arrays.lengths,
      self.arrays.reasons,
      self.arrays.term_sums,
      self.arrays.episode_overflow,
      self.arrays.obs_sum,
      self.arrays.obs_sumsq,
      self.arrays.obs_count,
      self.arrays.descriptors,
    )
    result = RolloutResult(
      returns=returns.astype(np.float64),
      lengths=lengths,
      reasons=reasons,
      term_sums=term_sums.astype(np.float64),
      overflow=overflow & OVERFLOW_MASK,
      ls_limit=(overflow & LS_LIMIT) != 0,
      descriptors=desc.astype(np.float64),
      obs_sum=obs_sum,
      obs_sumsq=obs_sumsq,
      obs_count=obs_count,
    )
    self.timing.readback += time.perf_counter() - t0
    return result

  def upload(
    self,
    params: np.ndarray,
    behaviour: np.ndarray,
    reset_seed: np.ndarray,
    noise_seed: np.ndarray,
    world_group: np.ndarray | None = None,
    norm_mean: np.ndarray | None = None,
    norm_std: np.ndarray | None = None,
    collect: np.ndarray | None = None,
    active: np.ndarray | None = None,
    action_noise: float = 0.0,
    columns: list[slice] | None = None,
  ) -> None:
    """Copies one batch's inputs to the device. params (nworld, nparam); behaviour, reset_seed,
    noise_seed, world_group, collect, active (nworld,); norm_mean/std (ngroup, nobs), identity when None.
    With ``columns`` (slices of worlds) only those worlds' parameters are copied: the parameters are the
    bulk of the upload (nworld × nparam), the rest is a few numbers per world."""
    t0 = time.perf_counter()
    n, L = self.nworld, self.layout
    if params.shape != (n, self.net.nparam):
      raise ValueError(f"params has shape {params.shape}; expected {(n, self.net.nparam)}")
    if self._graph is not None and action_noise != self.step.noise_std:
      self._graph = None  # the noise std is baked into the captured launches
    self.step.noise_std = float(action_noise)
    zeros = np.zeros(n, dtype=np.int32)
    with self._on_device():
      if columns is None:
        self.arrays.params.assign(np.ascontiguousarray(params.T, dtype=np.float32))
      else:
        for worlds in columns:
          self.arrays.params[:, worlds].assign(np.ascontiguousarray(params[worlds].T, dtype=np.float32))
      self.arrays.behaviour.assign(np.asarray(behaviour, dtype=np.int32))
      self.arrays.reset_seed.assign(np.asarray(reset_seed, dtype=np.int32))
      self.arrays.noise_seed.assign(np.asarray(noise_seed, dtype=np.int32))
      self.arrays.world_group.assign(zeros if world_group is None else np.asarray(world_group, dtype=np.int32))
      self.arrays.collect.assign(zeros if collect is None else np.asarray(collect, dtype=np.int32))
      self.arrays.active.assign(np.ones(n, np.int32) if active is None else np.asarray(active, dtype=np.int32))
      self.arrays.norm_mean.assign(np.zeros((self.ngroup, L.nobs), np.float32) if norm_mean is None else norm_mean.astype(np.float32))
      self.arrays.norm_std.assign(np.ones((self.ngroup, L.nobs), np.float32) if norm_std is None else norm_std.astype(np.float32))
    self.timing.upload += time.perf_counter() - t0

  def evaluate(self, *args, trajectory: Trajectory | None = None, **kwargs) -> RolloutResult:
    """Runs one episode in every active world (arguments as ``upload``) until all are done. Inactive worlds
    report length 0 and return 0. With a ``trajectory``, the steps run eagerly and are recorded into it (for
    replay and analysis: one host copy per step)."""
    self.reset(*args, **kwargs)
    if trajectory is None:
      while not self.advance().all():
        pass
    else:
      with self._on_device():
        while not self.done_worlds().all():
          self.step.run(trajectory)
    return self.results()
