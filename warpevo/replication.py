"""One ES replication: what it is (seed, config, network, strategy, algorithm) and its state
(``ReplicationState``: everything its future depends on, what a checkpoint holds), with the records it keeps.

Seeds: replication k uses seed + k for everything it draws (initial θ, noise, behaviours, episode seeds);
its post-evaluations use fixed initial conditions drawn from seed + k + POST_SEED_OFFSET.
"""

from __future__ import annotations

import dataclasses
import time
from typing import Any

import numpy as np

from .config import Config, done_fraction
from .es import ALGORITHMS
from .es.normalizer import Normalizer
from .log.arrays import encode
from .network import NetworkSpec
from .strategies import get_strategy

POST_SEED_OFFSET = 100000


SEED_MAX = 2**31 - 1
"""The largest episode seed drawn (the kernels' seeds are int32)."""


def post_seeds(seed: int, episodes: int) -> tuple[np.ndarray, np.ndarray]:
  """(reset seeds, action-noise seeds) of a replication's post-evaluation episodes: the same every
  generation (fixed initial conditions), drawn from seed + POST_SEED_OFFSET."""
  rng = np.random.default_rng(seed + POST_SEED_OFFSET)
  return rng.integers(SEED_MAX, size=episodes), rng.integers(SEED_MAX, size=episodes)


@dataclasses.dataclass
class Record:
  """A policy worth keeping: its parameters and the normaliser it ran with."""

  fitness: float = -np.inf
  theta: np.ndarray | None = None
  norm_mean: np.ndarray | None = None
  norm_std: np.ndarray | None = None
  generation: int | None = None

  def offer(self, fitness: float, theta, norm_mean, norm_std, generation: int) -> None:
    if np.isfinite(fitness) and fitness > self.fitness:
      self.fitness, self.generation = float(fitness), generation
      self.theta, self.norm_mean, self.norm_std = theta.copy(), norm_mean.copy(), norm_std.copy()

  def encoded(self) -> dict:
    """For the log: fitness (None until one is offered), generation and, once set, the policy's arrays."""
    out: dict = {"fitness": self.fitness if np.isfinite(self.fitness) else None, "generation": self.generation}
    if self.theta is not None and self.norm_mean is not None and self.norm_std is not None:
      out |= {"theta": encode(self.theta), "norm_mean": encode(self.norm_mean), "norm_std": encode(self.norm_std)}
    return out


@dataclasses.dataclass
class Pending:
  """An individual waiting for its post-evaluation (which runs with the normaliser of its batch)."""

  theta: np.ndarray
  generation: int


@dataclasses.dataclass
class ReplicationState:
  """Everything a replication's future depends on, and all that a checkpoint holds (warpevo.checkpoint
  encodes and decodes it whole): a run resumed from it continues exactly as it would have."""

  es: Any  # the ESState of the replication's algorithm (warpevo.es.ALGORITHMS)
  norm: Normalizer
  rng: np.random.Generator
  generation: int = 0
  steps: int = 0
  training: bool = True  # still evolving
  pending: Pending | None = None  # the individual chosen last generation, awaiting its post-evaluation
  post_evaluations: int = 0
  failed_in_a_row: int = 0  # generations in a row in which every training episode failed
  best: Record = dataclasses.field(default_factory=Record)
  best_post: Record = dataclasses.field(default_factory=Record)
  wall_time: float = 0.0  # seconds of training so far


class Replication:
  """One ES run: what it is (seed, config, network, strategy, algorithm) and its state."""

  def __init__(self, index: int, seed: int, cfg: Config, net: NetworkSpec):
    self.index, self.seed, self.cfg, self.net = index, seed, cfg, net
    self.strategy = get_strategy(cfg.strategy.name, cfg.strategy.post_episodes)
    self.individuals = 2 * cfg.es.pairs + 1
    self.ntrain = self.individuals * self.strategy.episodes  # training episodes a generation
    self.algorithm = ALGORITHMS[cfg.es.name]  # es.name's module: its ESState, ask and tell
    rng = np.random.default_rng(seed)
    es = self.algorithm.ESState.init(net.init(rng, cfg.network.init_norm_hidden, cfg.network.init_norm_out), cfg.es)
    self.state = ReplicationState(es, Normalizer.init(net.nin, cfg.es.normalizer_var_floor), rng)
    self.post_reset_seed, self.post_noise_seed = post_seeds(seed, cfg.strategy.post_episodes)
    self.started = time.perf_counter()  # the clock wall_time counts from (moved back on resume)

  def restore(self, state: ReplicationState) -> None:
    """Continues from `state` (a checkpoint's), its clock moved back by the training it had done."""
    self.state = state
    self.started = time.perf_counter() - state.wall_time

  @property
  def active(self) -> bool:
    return self.state.training or self.state.pending is not None

  def out_of_budget(self) -> bool:
    return done_fraction(self.state.steps, self.state.generation, self.cfg.budget_steps, self.cfg.max_generations) >= 1

  def summary(self) -> dict:
    return {
      "seed": self.seed,
      "best_fitness": self.state.best.fitness if np.isfinite(self.state.best.fitness) else None,
      "best_post_fitness": self.state.best_post.fitness if np.isfinite(self.state.best_post.fitness) else None,
      "best_post_generation": self.state.best_post.generation,
      "steps": self.state.steps,
      "generations": self.state.generation,
      "wall_time": self.state.wall_time,
    }
