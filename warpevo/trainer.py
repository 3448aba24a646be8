"""The training loop: R independent ES replications (warpevo.replication) evaluated side by side in one MJWarp batch.

Each replication owns a slot of W worlds: its 2·pairs + 1 individuals (candidates, then the centroid) ×
the strategy's episodes, then ``post_episodes`` worlds for the post-evaluation. The post-evaluation of the
individual chosen at generation g (the better of centroid and best candidate) feeds only the best-so-far
records, so it runs in the slot with generation g + 1: one sequential rollout per generation. The
replications do not wait for each other: as soon as every episode of a slot has ended (checked every
``rollout.check_every`` control steps) that replication takes its ES step and starts its next generation
in its slot while the other slots run on — each replication's pace is set by its own longest episode, not
by the batch's. A replication that has stopped keeps its slot idle; its last post-evaluation runs alone
in its slot. With ``rollout.overlap`` (on for CUDA) the other slots' next control steps are launched before
the host takes those ES steps, so the GPU runs while the host computes.

With ``rollout.streams`` = S > 1 the replications are split into S trainers, each with its own rollout on
its own CUDA stream (``Runner``), run in turn so that the GPU works on the others while the host waits for
one or takes its ES steps; the replications are independent, so the split changes no result. The other way
round, runs trained together whose physics match (``share_key``) put their replications into one trainer
(``Runner.together``): one batch, each replication in its own slot with its own strategy and network type
(standard or gated, of one shape), one control step's latency for all.
"""

from __future__ import annotations

import time

import numpy as np

from . import descriptors, envs, generation
from .config import Config
from .envs import BEHAVIOURS
from .envs.layout import policy_network
from .generation import Batch, Slot
from .replication import Replication
from .rollout import Rollout, RolloutResult, Trajectory


def share_key(cfg: Config) -> str:
  """What runs must agree on to share a batch: the env and its physics, the rollout settings, the hidden
  layer's size and the action noise (the policy's shape and what the captured launches bake in)."""
  return repr((cfg.env, cfg.physics, cfg.rollout, cfg.network.hidden, cfg.network.action_noise))


class Trainer:
  """Builds one rollout for the replications of ``cfg`` (seeds: ``seeds``, default seed … seed +
  replications − 1) and of the runs ``joined`` to it ((config, seeds or None) each; their share_key must
  match cfg's), and runs them to their budgets. ``cfg`` stands for what they share (share_key); all else is
  each replication's own (``Replication.cfg``). The rollout is built on first use (``rollout``), after a
  resume has restored the replications: one already done gets a slot of BEHAVIOURS worlds, for its best
  policy's episodes at the end, not a generation's."""

  def __init__(self, cfg: Config, device: str, seeds: list[int] | None = None, joined: list[tuple[Config, list[int] | None]] | None = None):
    self.cfg = cfg
    self.env = envs.spec(cfg.env)
    self.net = policy_network(self.env, cfg.physics, cfg.network)
    self.members: list[list[Replication]] = []  # the replications of cfg, then of each joined run
    self.reps: list[Replication] = []
    for c, s in [(cfg, seeds), *(joined or [])]:
      if share_key(c) != share_key(cfg):
        raise ValueError(f"a run joined to a batch must match its physics, rollout and network shape: {share_key(c)} vs {share_key(cfg)}")
      net = self.net if c is cfg else policy_network(self.env, c.physics, c.network)
      reps = [Replication(len(self.reps) + k, seed, c, net) for k, seed in enumerate(range(c.seed, c.seed + c.replications) if s is None else s)]
      self.members.append(reps)
      self.reps += reps
    self.seeds = [r.seed for r in self.reps]
    self.R = len(self.reps)
    self.device = device
    self._rollout: Rollout | None = None
    self.slots: list[Slot] = []  # set with the rollout
    self.x: dict[str, np.ndarray] = {}  # the slots' inputs, set with the rollout
    # Host seconds per phase of step(), summed: ES ask + batch inputs, the rollout, ES tell + statistics.
    self.wall = {"prepare": 0.0, "evaluate": 0.0, "consume": 0.0}
    self.in_flight: list[Batch | None] = [None] * self.R  # what each slot is running
    self.slot_started = [0.0] * self.R  # host clock at each slot's start
    self.launched = False  # control steps launched and not yet waited for
    self.draining: set[int] = set()  # replications (by index) that start nothing new: a clean stop

  @property
  def rollout(self) -> Rollout:
    """The batch: each replication's slot (``slots``) as wide as its generation and post-evaluation, or,
    for one not active when it is built, BEHAVIOURS worlds."""
    if self._rollout is None:
      for rep in self.reps:
        lo = self.slots[-1].hi if self.slots else 0
        mid = lo + (rep.ntrain if rep.active else BEHAVIOURS)
        self.slots.append(Slot(lo, mid, mid + (rep.cfg.strategy.post_episodes if rep.active else 0)))
      ngated = np.array([r.net.ngated for r in self.reps])
      cfg = self.cfg
      self._rollout = Rollout(self.env, cfg.env, cfg.physics, self.net, self.slots[-1].hi, self.device, cfg.rollout, ngroup=self.R, group_ngated=ngated)
      self.x = self._empty_inputs()
    return self._rollout

  @property
  def overlap(self) -> bool:
    """``rollout.overlap``, null meaning on for CUDA (a rollout with a stream)."""
    return self.rollout.stream is not None if self.cfg.rollout.overlap is None else self.cfg.rollout.overlap

  def _empty_inputs(self) -> dict[str, np.ndarray]:
    """Inputs with every world inactive and each replication's current normaliser, keyed by Rollout.upload's
    parameter names."""
    n = self.rollout.nworld
    x: dict[str, np.ndarray] = {
      "params": np.zeros((n, self.net.nparam)),
      "behaviour": np.zeros(n, np.int32),
      "reset_seed": np.zeros(n, np.int64),
      "noise_seed": np.zeros(n, np.int64),
      "world_group": np.concatenate([np.full(s.hi - s.lo, k) for k, s in enumerate(self.slots)]).astype(np.int32),
      "collect": np.zeros(n, np.int32),
      "active": np.zeros(n, np.int32),
      "norm_mean": np.stack([r.state.norm.mean for r in self.reps]),
      "norm_std": np.stack([r.state.norm.std for r in self.reps]),
    }
    return x

  def _evaluate(self, x: dict[str, np.ndarray], trajectory: Trajectory | None = None) -> RolloutResult:
    return self.rollout.evaluate(**x, action_noise=self.cfg.network.action_noise, trajectory=trajectory)

  def _upload(self, x: dict[str, np.ndarray], columns: list[slice]) -> None:
    self.rollout.upload(**x, action_noise=self.cfg.network.action_noise, columns=columns)

  def begin(self) -> bool:
    """Starts the next generation (and/or pending post-evaluation) of every active replication whose slot
    is free (but none draining) and, unless ``end`` already did, launches the next ``check_every`` control
    steps without waiting for them; returns whether any slot is running."""
    t0 = time.perf_counter()
    rollout = self.rollout
    fresh = [r for r in self.reps if r.active and self.in_flight[r.index] is None and r.index not in self.draining]
    for rep in fresh:
      b = generation.prepare(rep)
      self.in_flight[rep.index] = b
      generation.fill(self.x, rep, self.slots[rep.index], b)
    t1 = time.perf_counter()
    if fresh:
      slots = [slice(self.slots[rep.index].lo, self.slots[rep.index].hi) for rep in fresh]
      self._upload(self.x, slots)
      starting = np.zeros(rollout.nworld, bool)
      for rep, worlds in zip(fresh, slots):
        starting[worlds] = True
        self.slot_started[rep.index] = t1
      rollout.start(starting)
    busy = any(b is not None for b in self.in_flight)
    if busy and not self.launched:
      rollout.launch()
      self.launched = True
    self.wall["prepare"] += t1 - t0
    self.wall["evaluate"] += time.perf_counter() - t1
    return busy

  def end(self) -> list[tuple[Replication, dict]]:
    """Waits for the control steps launched last and takes the ES steps of the replications whose slots
    finished in them — with ``overlap``, after launching the next control steps of the slots still running
    (a finished slot's worlds are frozen, so its results are read first and its restart queues behind
    them); returns the statistics of each replication that completed a generation."""
    if not self.launched:
      return []
    t0 = time.perf_counter()
    self.launched = False
    done = self.rollout.wait()
    finished = [k for k, b in enumerate(self.in_flight) if b is not None and done[self.slots[k].lo : self.slots[k].hi].all()]
    if not finished:
      self.wall["evaluate"] += time.perf_counter() - t0
      return []
    res = self.rollout.results()
    if self.overlap and any(b is not None and k not in finished for k, b in enumerate(self.in_flight)):
      self.rollout.launch()
      self.launched = True
    t1 = time.perf_counter()
    out = []
    for k in finished:
      batch = self.in_flight[k]
      self.in_flight[k] = None
      assert batch is not None
      slot = self.slots[k]
      collected = self.x["collect"][slot.lo : slot.mid].astype(bool)
      stats = generation.consume(self.reps[k], self.env, slot, batch, res, collected, t1 - self.slot_started[k])
      if stats is not None:
        out.append((self.reps[k], stats))
    self.wall["evaluate"] += t1 - t0
    self.wall["consume"] += time.perf_counter() - t1
    return out

  def step(self) -> list[tuple[Replication, dict]]:
    """Turns (``turn``) until some replication completes a generation or none runs; returns the statistics
    of each that completed one (their next generations already started)."""
    out: list[tuple[Replication, dict]] = []
    while self.running and not out:
      turn(self, out.extend)
    return out

  def best_episodes(self, reps: list[Replication] | None = None) -> dict[int, list[dict]]:
    """Per replication of ``reps`` (default all; by seed) with a post-evaluated policy: one recorded episode
    per behaviour of its best post-evaluation policy, on that post-evaluation's first initial conditions (one
    eager batch)."""
    x = self._empty_inputs()  # (builds the rollout and its slots if nothing started yet)
    worlds = {}
    for rep in self.reps if reps is None else reps:
      if rep.state.best_post.theta is None:
        continue
      x["norm_mean"][rep.index], x["norm_std"][rep.index] = rep.state.best_post.norm_mean, rep.state.best_post.norm_std
      for b in range(BEHAVIOURS):
        w = self.slots[rep.index].lo + b
        x["params"][w], x["behaviour"][w], x["active"][w] = rep.state.best_post.theta, b, 1
        x["reset_seed"][w], x["noise_seed"][w] = rep.post_reset_seed[0], rep.post_noise_seed[0]
        worlds[(rep.index, b)] = w
    if not worlds:
      return {}
    traj = Trajectory()
    res = self._evaluate(x, traj)
    out: dict[int, list[dict]] = {}
    described = descriptors.describe(res.descriptors, res.lengths, res.reasons)
    classes = descriptors.classify(self.env.classes, x["behaviour"], described)
    for (k, b), w in worlds.items():
      ep = {"behaviour": b, "return": float(res.returns[w]), "length": int(res.lengths[w]), "class": str(classes[w])}
      ep["descriptors"] = {name: float(described[name][w]) for name in descriptors.MEASURES}
      out.setdefault(self.reps[k].seed, []).append(ep | traj.world(w))
    return out

  def drain(self, reps: list[Replication] | None = None) -> None:
    """``reps`` (default all) start nothing new; their running slots finish (a clean stop)."""
    self.draining |= {r.index for r in (self.reps if reps is None else reps)}

  def running_any(self, reps: list[Replication]) -> bool:
    """Whether any of ``reps`` has a slot running or, not draining, work left."""
    return any(self.in_flight[r.index] is not None or (r.active and r.index not in self.draining) for r in reps)

  @property
  def running(self) -> bool:
    return self.running_any(self.reps)

  def run(self) -> list[Replication]:
    while self.running:
      self.step()
    return self.reps


def turn(trainer: Trainer, record) -> None:
  """The one step every loop over generations takes (Trainer.step, Runner.turn, warpevo.job.drive):
  wait for the trainer's control steps, hand the generations completed in them to ``record(list of
  (replication, statistics))`` — to log and checkpoint them before the next start draws from the
  replications' RNGs — and start free slots and launch its next control steps."""
  out = trainer.end()
  if out:
    record(out)
  trainer.begin()


class Runner:
  """One run's replications and the trainers they are in: by default ``rollout.streams`` trainers of its
  own (each its own rollout and CUDA stream), advanced in turn — each trainer's next control steps are
  launched as soon as its last ones are read, so the GPU runs the others' while the host waits for one or
  takes its ES steps; or (``together``) a trainer shared with other runs."""

  def __init__(self, cfg: Config, device: str, shared: tuple[Trainer, list[Replication]] | None = None):
    if shared is None:
      groups = np.array_split(np.arange(cfg.replications), min(cfg.rollout.streams, cfg.replications))
      self.trainers = [Trainer(cfg, device, [cfg.seed + int(k) for k in g]) for g in groups]
      self.own = [t.reps for t in self.trainers]  # its replications in each of its trainers
    else:
      self.trainers, self.own = [shared[0]], [shared[1]]
    self.reps = [r for reps in self.own for r in reps]
    self.runs = len(self.trainers[0].members)  # runs in its batch (1 unless shared)

  @property
  def nworld(self) -> int:
    """Worlds in its trainers' batches (built on this first use)."""
    return sum(t.rollout.nworld for t in self.trainers)

  @staticmethod
  def together(runs: list[tuple[Config, str]]) -> list[Runner]:
    """Runners for runs ((config, device) each) trained side by side: those on one device whose share_key
    matches and ``rollout.share`` is on (and ``rollout.streams`` 1) share one trainer, the others get
    their own."""
    groups: dict[tuple, list[int]] = {}
    for i, (cfg, device) in enumerate(runs):
      key = (device, share_key(cfg)) if cfg.rollout.share and cfg.rollout.streams == 1 else (i,)
      groups.setdefault(key, []).append(i)
    runners: dict[int, Runner] = {}
    for members in groups.values():
      (cfg, device), *_ = (runs[i] for i in members)
      if len(members) == 1:
        runners[members[0]] = Runner(cfg, device)
        continue
      t = Trainer(cfg, device, joined=[(runs[i][0], None) for i in members[1:]])
      for i, reps in zip(members, t.members):
        runners[i] = Runner(runs[i][0], device, (t, reps))
    return [runners[i] for i in range(len(runs))]

  @property
  def running(self) -> bool:
    return any(t.running_any(reps) for t, reps in zip(self.trainers, self.own))

  def drain(self) -> None:
    """Start nothing new; let the running slots finish (a clean stop)."""
    for t, reps in zip(self.trainers, self.own):
      t.drain(reps)

  def turn(self, record) -> None:
    """One ``turn`` of each of its trainers."""
    for t in self.trainers:
      turn(t, record)

  def step(self) -> list[tuple[Replication, dict]]:
    """Turns until some replication completes a generation or none runs; returns the statistics of each
    that completed one (their next generations already started: to checkpoint, use ``turn``)."""
    out: list[tuple[Replication, dict]] = []
    while self.running and not out:
      self.turn(out.extend)
    return out

  def best_episodes(self) -> dict[int, list[dict]]:
    """Trainer.best_episodes of this run's replications, by seed."""
    return {seed: eps for t, reps in zip(self.trainers, self.own) for seed, eps in t.best_episodes(reps).items()}
