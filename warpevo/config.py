"""The typed configuration schema: one dataclass per config group, registered in Hydra's ConfigStore.

Defaults are the study's numbers (docs/protocol.md). warpevo/conf/ holds the group choices and presets; this module
holds the types, defaults and meaning of every key, and ``validate`` the checks a type cannot express.
"""

from __future__ import annotations

import dataclasses
import types
import typing
from dataclasses import dataclass, field
from typing import Any

from omegaconf import MISSING

GROUPS = ("env", "network", "strategy", "es", "experiment")
"""Hydra's config groups: warpevo/conf/'s folders, each a choice on the command line (``env=ant``)."""


@dataclass
class TermConfig:
  kind: str = MISSING
  """The term's kind, from the reward library (warpevo.envs.TERM_KINDS): progress, abs_progress,
  jump, displacement, heading, alive, ctrl_sq or at_limit (warpevo/kernels/reward.py says what each is)."""
  angle_deg: float = 0.0
  """heading terms: the direction rewarded, degrees left of where the torso faces."""


@dataclass
class ClassesConfig:
  rule: str = "axis"
  """How an episode is named (warpevo.descriptors.classify): axis (forward, in place, backward or falls, by
  the displacement along x) or heading (commanded heading, another heading, stays or falls)."""
  commanded: list[str] = field(default_factory=lambda: ["forward", "in place"])
  """axis rule: the class each commanded behaviour (1, 2) asks for."""
  headings: list[float] = field(default_factory=lambda: [45.0, -45.0])
  """heading rule: the commanded headings of behaviours 1 and 2, degrees left of +x (each named "commanded
  heading")."""


@dataclass
class RobotConfig:
  mjcf: str = MISSING
  """The model: a file of warpevo/envs/models (hopper.xml), a path relative to the env/ folder of a Hydra
  search path that holds the robot's YAML, or an absolute path."""
  root: str = "planar"
  """The root joint: planar (slide x, slide z, hinge y, its model's first three joints) or free (a free
  joint, its first)."""
  torso: str = "torso"
  """The body whose pose the observation, rewards, termination and descriptors read."""
  feet: list[str] = field(default_factory=list)
  """Geoms whose floor contact is observed (in this order) and counts hops."""
  fatal_contacts: list[str] = field(default_factory=list)
  """Feet whose floor contact (the previous step's, as observed) ends the episode as a fall."""
  z_fall: float | None = None
  """The episode ends as a fall when the torso's z is at or below this (m); null: never."""
  pitch_limit: float | None = None
  """... or when |pitch| reaches this (rad); null: never."""
  target: list[float] = field(default_factory=lambda: [1000.0, 0.0])
  """(x, y) of the point progress is measured toward, and the observation's angle to target (m)."""
  observation: list[str] = field(default_factory=lambda: ["torso", "joints", "feet"])
  """The observation's blocks in order (warpevo/kernels/observation.py): torso (8 values), joints (2 per
  actuated joint), feet (1 per foot); the two behaviour inputs always follow."""
  terms: dict[str, TermConfig] = field(default_factory=dict)
  """The reward terms computed every step, by name (the names the log's term_sums use)."""
  rewards: dict[str, list[dict[str, Any]]] = field(default_factory=dict)
  """Per reward variant (``env.reward_variant``), per behaviour (two), each term's weight: a number,
  ``NUMBER/dt``, or an env setting ``[-]jump_weight`` / ``[-]displacement_weight``; a term not named weighs 0."""
  classes: ClassesConfig = field(default_factory=ClassesConfig)
  """How an episode's behaviour is named."""


@dataclass
class EnvConfig:
  name: str = MISSING
  """The robot's name: hopper, ant, walker2d or half_cheetah (warpevo/conf/env/), or a robot of one's own
  (a YAML on Hydra's search path; docs/architecture.md, "Add a robot")."""
  robot: RobotConfig | None = None
  """What the robot is (set by its env file); null: the package's robot of that name (logs from before
  robots were data, configs built in code)."""
  max_steps: int = 500
  """Control steps per episode at most."""
  reward_variant: str = "paper"
  """Which of the robot's rewards (a key of ``env.robot.rewards``). Hopper and Ant: paper (as the paper states
  them) or reference_code (as the study's code ran); the Hopper also, beyond the study, in_place: the paper's,
  behaviour 2 also paying displacement_weight per metre of the torso's distance from its start, every step.
  walker2d and half_cheetah: progress_alive (progress and pybullet's alive bonus of 1 a live step, their
  default) or progress (progress alone)."""
  jump_weight: float = 2.0
  """Hopper behaviour 2: weight of |Δh|/dt (2.0 in the paper; the code used 1.0 for strategy 1 runs); a
  weight the robot's rewards name as ``jump_weight``."""
  displacement_weight: float = 1.0
  """Hopper behaviour 2 under reward_variant=in_place (as ``-displacement_weight``): cost per step of each metre from the start. At 1 a
  hop 1 m away (the edge of the in-place class, docs/behaviours.md) loses about half of what a good in-place
  hop earns per step (2·|Δh|/dt ≈ 2.4 at a return of 1200 over 500 steps); one that drifts 5 m loses it all."""
  reset_noise: float = 0.1
  """Actuated joints start uniform(−reset_noise, reset_noise) rad around 0."""


@dataclass
class PhysicsConfig:
  integrator: str = "euler"
  """MuJoCo integrator: euler, implicitfast or rk4."""
  solver: str = "newton"
  """Constraint solver: newton or cg."""
  cone: str = "elliptic"
  """Friction cone: elliptic or pyramidal. Elliptic is the default: MJWarp then matches MuJoCo C step for step
  (~2e-7), so a replay in MuJoCo C reproduces a run; pyramidal cones differ in their tangent frames."""
  iterations: int = 10
  """Constraint solver iterations per substep."""
  ls_iterations: int = 40
  """Line-search iterations per solver iteration. At the study's 20 the line search often runs out before it
  converges in a trained Hopper's episodes; 40 lets it converge at about the same cost and returns
  (BENCHMARKS.md, "The line search"). An episode that still hits the cap is counted (``ls_limit`` in the log
  and the progress line), not failed."""
  timestep: float = 0.004125
  """Physics substep in seconds (pybullet's)."""
  substeps: int = 4
  """Physics substeps per control step (control dt = substeps · timestep = 0.0165 s)."""


@dataclass
class NetworkConfig:
  type: str = "standard"
  """standard (tanh hidden layer) or gated (neuro-regulated: half the hidden units gate the other half)."""
  hidden: int = 50
  """Hidden units (the study: 50 for the Hopper, 100 for the Ant; set by the env group)."""
  split: str = "paper"
  """Gated network only: paper (nhidden/2 gated units) or reference_code ((nin + nhidden)/2 − nin units)."""
  action_noise: float = 0.01
  """Std of the Gaussian noise added to the outputs during evaluation."""
  init_norm_hidden: float = 1.0
  """L2 norm of each hidden neuron's incoming weights at initialisation."""
  init_norm_out: float = 0.01
  """L2 norm of each output neuron's incoming weights at initialisation."""


@dataclass
class StrategyConfig:
  name: str = MISSING
  """per_behaviour (strategy 1: one episode per behaviour) or paired (strategy 2: one behaviour per pair)."""
  post_episodes: int = 4
  """Episodes of each post-evaluation, on fixed initial conditions, alternating the behaviours."""


@dataclass
class ESConfig:
  name: str = "openai"
  """The ES algorithm (warpevo.es.ALGORITHMS): openai (OpenAI-ES, Salimans et al. 2017: the study's), pgpe
  (Sehnke et al. 2010), snes (Schaul et al. 2011) or cmaes (separable CMA-ES, Ros & Hansen 2008); each
  samples antithetic pairs. conf/es/ holds each one's defaults."""
  pairs: int = 20
  """Antithetic pairs per generation (2·pairs perturbed evaluations)."""
  sigma: float = 0.02
  """Perturbation std (pgpe, snes, cmaes: its starting value, adapted from there)."""
  lr: float = 0.01
  """Adam stepsize (openai, pgpe's centre); snes: the mean's learning rate η_μ; cmaes: not used."""
  sigma_lr: float | None = None
  """pgpe: σ's stepsize α_σ (null: 0.1); snes: η_σ (null: (3 + ln d)/(5√d)); not used by openai and cmaes."""
  lr_decay: float = 1.0
  """Adam step t takes the stepsize lr·lr_decay^(t−1): 1 keeps it constant (the study); below 1 it shrinks
  every generation (a schedule: large steps while the behaviours are found, smaller ones to refine them;
  how it did on the Hopper: BENCHMARKS.md)."""
  beta1: float = 0.9
  """Adam's first-moment decay."""
  beta2: float = 0.999
  """Adam's second-moment decay."""
  epsilon: float = 1e-8
  """Adam's denominator offset."""
  weight_decay: float = 0.005
  """Added to the update direction as weight_decay·θ."""
  rank_within: str = "all"
  """Centered ranks over every candidate (all, the study) or among the episodes of the same behaviour,
  averaged over a candidate's episodes (behaviour: each behaviour weighs the same in the update, so neither
  can be traded for the other unseen; how it did on the Hopper: BENCHMARKS.md; on the Walker2d and the
  HalfCheetah: docs/study.md)."""
  normalizer_fraction: float = 0.01
  """Fraction of episodes whose observations update the normaliser (the study: ~1%)."""
  normalizer_all: bool = False
  """Use every episode's observations for the normaliser instead of a sampled fraction."""
  normalizer_var_floor: float = 0.01
  """Floor of the normaliser's variance."""


@dataclass
class RolloutConfig:
  check_every: int = 10
  """Control steps between checks which slots have finished (one host sync each): a replication starts its
  next generation at the first check after its last episode ends."""
  graph: bool = True
  """Capture the control steps as a graph and replay it (CUDA graph; on the CPU Warp's recorded launches).
  false: launch every kernel from Python each step (slow; for debugging)."""
  overlap: bool | None = None
  """When slots finish, launch the batch's next ``check_every`` control steps before the host takes their ES
  steps and uploads their next generation, so the GPU runs the other slots meanwhile; a refilled slot then
  starts one check later (results do not depend on it). null: on for CUDA (measured in BENCHMARKS.md), off on
  the CPU (whose launches run in the calling thread: nothing overlaps, the later start only costs)."""
  streams: int = 1
  """Split the replications into this many batches, each with its own rollout on its own CUDA stream, run in
  turn: while the host waits for one or takes its ES steps, the others' control steps run on the GPU (small
  batches leave most of it idle). Capped at ``replications``; results do not depend on it. One batch pays a
  control step's latency once, several pay it each, so more streams help only where that latency is small
  against the work (BENCHMARKS.md)."""
  share: bool = True
  """With ``together=true``: share one batch (one rollout, one graph, one control step's latency) with the
  sweep's other jobs on the same device whose env, physics, rollout settings, hidden units and action noise
  match — whatever their strategy or network type (standard or gated in either split) — instead of a batch of
  its own on its own CUDA stream. Needs ``streams`` 1; results do not depend on it. On a GPU one batch pays one
  control step's latency for all (BENCHMARKS.md); on the CPU, whose cost is compute per world, it saves
  nothing."""


@dataclass
class Config:
  env: EnvConfig = field(default_factory=EnvConfig)
  physics: PhysicsConfig = field(default_factory=PhysicsConfig)
  network: NetworkConfig = field(default_factory=NetworkConfig)
  strategy: StrategyConfig = field(default_factory=StrategyConfig)
  es: ESConfig = field(default_factory=ESConfig)
  rollout: RolloutConfig = field(default_factory=RolloutConfig)
  seed: int = 1
  """Seed of the first replication; replication k uses seed + k."""
  replications: int = 1
  """Independent ES runs evaluated side by side in one MJWarp batch."""
  device: str = "auto"
  """auto (CUDA when present), cpu, cuda:N, or per_job (GPU job number mod GPU count: parallel sweeps)."""
  budget_steps: int = 50_000_000
  """Stop at the first generation boundary past this many live episode steps (per replication)."""
  max_generations: int | None = None
  """Also stop after this many generations."""
  max_failed_generations: int = 10
  """A generation in which every training episode failed (non-finite state or overflowed buffers: exploded
  physics) takes no ES step and is counted (``es_step`` false in the log); this many in a row in one
  replication stop the run (checkpointed, exit 1): its parameters or physics settings are broken."""
  wall_limit: float | None = None
  """Seconds of training (from the first generation's start, after building the batch) after which no
  replication starts another generation: the running ones finish,
  every replication is checkpointed and the run exits unfinished (no summary.json); ``resume=RUN_DIR``
  continues it exactly. For jobs with a time limit (a SLURM slot, a short allocation). Warp compiles the
  kernels at the first generation's launches, so on an empty kernel cache (``WARP_CACHE_PATH``) that
  compile, tens of seconds on a GPU, is inside the limit."""
  quiet: bool = False
  """No header, progress or summary lines on the terminal (they still go to the run dir's train.log)."""
  together: bool = False
  """Multirun (``-m``) with Hydra's basic launcher: run the sweep's jobs side by side in this one process
  instead of one after another — jobs whose physics match share one batch (``rollout.share``), the others'
  trainers take turns, each on its own CUDA stream, so small jobs share the GPU (BENCHMARKS.md).
  Results are as if run apart; progress lines are prefixed ``[job N]``."""
  checkpoint_every: int = 100
  """Generations between checkpoints in the log (and one at the end, and at a wall_limit or signal stop).
  What a kill can lose; each costs ~51 KB (Hopper) or ~160 KB (Ant) of log, against ~0.2 KB per generation."""
  resume: str | None = None
  """A run dir to continue from its last checkpoints (its own config is used; see warpevo/resume.py)."""
  resume_force: bool = False
  """Resume even when an override would change results."""
  auto_resume: bool = False
  """If the run dir already holds this run (a requeued job): continue its unfinished logs, do nothing if it
  finished, start afresh if it stopped before its first checkpoint. Without it a fresh run into a directory
  that holds a run is refused."""


def done_fraction(steps: float, generation: int, budget_steps: int, max_generations: int | None) -> float:
  """How far a replication is toward the nearer of its limits (step budget, generation limit): at 1 or
  more it has reached one and starts no further generation."""
  frac = steps / budget_steps
  return frac if max_generations is None else max(frac, generation / max_generations)


def at_limit(entry: dict, config: dict) -> bool:
  """Whether a logged generation or checkpoint (``steps``, ``generation``) has reached a limit of the logged
  config it was run under (``budget_steps``, ``max_generations``)."""
  return done_fraction(entry["steps"], entry["generation"], config["budget_steps"], config.get("max_generations")) >= 1


NETWORK_TYPES = ("standard", "gated")
GATED_SPLITS = ("paper", "reference_code")
RANK_WITHIN = ("all", "behaviour")


def _check(ok: bool, message: str) -> None:
  if not ok:
    raise ValueError(message)


def validate(cfg: Config) -> None:
  """Checks of values a type cannot express; raises ValueError naming the value and the valid range."""
  from . import envs

  spec = envs.spec(cfg.env)  # the robot: its names, kinds, variant and weights
  _check(cfg.network.type in NETWORK_TYPES, f"unknown network {cfg.network.type!r}; valid choices: {', '.join(NETWORK_TYPES)}")
  _check(cfg.network.split in GATED_SPLITS, f"unknown network.split {cfg.network.split!r}; valid choices: {', '.join(GATED_SPLITS)}")
  _check(cfg.es.rank_within in RANK_WITHIN, f"unknown es.rank_within {cfg.es.rank_within!r}; valid choices: {', '.join(RANK_WITHIN)}")
  from .strategies import STRATEGIES  # the one list of strategies: their implementations

  _check(cfg.strategy.name in STRATEGIES, f"unknown strategy {cfg.strategy.name!r}; valid choices: {', '.join(STRATEGIES)}")
  from .es import ALGORITHMS  # the one list of ES algorithms: their modules (warpevo/conf/es/ has a file each)

  _check(cfg.es.name in ALGORITHMS, f"unknown es.name {cfg.es.name!r}; valid choices: {', '.join(ALGORITHMS)}")
  positive = {
    "env.max_steps": cfg.env.max_steps,
    "physics.timestep": cfg.physics.timestep,
    "physics.substeps": cfg.physics.substeps,
    "physics.iterations": cfg.physics.iterations,
    "physics.ls_iterations": cfg.physics.ls_iterations,
    "network.hidden": cfg.network.hidden,
    "strategy.post_episodes": cfg.strategy.post_episodes,
    "es.pairs": cfg.es.pairs,
    "es.sigma": cfg.es.sigma,
    "es.lr": cfg.es.lr,
    "es.epsilon": cfg.es.epsilon,
    "es.normalizer_var_floor": cfg.es.normalizer_var_floor,
    "rollout.check_every": cfg.rollout.check_every,
    "rollout.streams": cfg.rollout.streams,
    "replications": cfg.replications,
    "checkpoint_every": cfg.checkpoint_every,
    "max_failed_generations": cfg.max_failed_generations,
    "budget_steps": cfg.budget_steps,
  }
  for key, value in positive.items():
    _check(value > 0, f"{key}={value} must be > 0")
  _check(0 < cfg.es.lr_decay <= 1, f"es.lr_decay={cfg.es.lr_decay} must be in (0, 1]")
  _check(cfg.es.sigma_lr is None or cfg.es.sigma_lr > 0, f"es.sigma_lr={cfg.es.sigma_lr} must be > 0")
  _check(cfg.max_generations is None or cfg.max_generations > 0, f"max_generations={cfg.max_generations} must be > 0")
  _check(cfg.wall_limit is None or cfg.wall_limit > 0, f"wall_limit={cfg.wall_limit} must be > 0")
  _check(0 <= cfg.es.beta1 < 1 and 0 <= cfg.es.beta2 < 1, f"es.beta1={cfg.es.beta1}, es.beta2={cfg.es.beta2} must be in [0, 1)")
  _check(0 < cfg.es.normalizer_fraction <= 1, f"es.normalizer_fraction={cfg.es.normalizer_fraction} must be in (0, 1]")
  _check(cfg.es.weight_decay >= 0, f"es.weight_decay={cfg.es.weight_decay} must be >= 0")
  _check(cfg.env.displacement_weight >= 0, f"env.displacement_weight={cfg.env.displacement_weight} must be >= 0")
  _check(cfg.env.reset_noise >= 0, f"env.reset_noise={cfg.env.reset_noise} must be >= 0")
  _check(cfg.network.action_noise >= 0, f"network.action_noise={cfg.network.action_noise} must be >= 0")
  for key, value in {"seed": cfg.seed, "network.init_norm_hidden": cfg.network.init_norm_hidden, "network.init_norm_out": cfg.network.init_norm_out}.items():
    _check(value >= 0, f"{key}={value} must be >= 0")
  # The physics choices and the network's shape, as the run will build them (the model loads in milliseconds).
  from .envs.layout import policy_network

  policy_network(spec, cfg.physics, cfg.network)


def register() -> None:
  """Registers the schema as ``config_schema`` for warpevo/conf/config.yaml's defaults list."""
  from hydra.core.config_store import ConfigStore

  ConfigStore.instance().store(name="config_schema", node=Config)


def to_dict(cfg: Config) -> dict:
  return dataclasses.asdict(cfg)


def to_config(node) -> Config:
  """The typed Config of a composed or merged OmegaConf node."""
  from omegaconf import OmegaConf

  cfg = OmegaConf.to_object(node)
  if not isinstance(cfg, Config):
    raise TypeError(f"expected a Config node, got {type(cfg).__name__}")
  return cfg


def nested(t) -> tuple[type | None, bool]:
  """What a schema field of type t holds of the schema: its dataclass (t's own, X's of ``X | None``, or the
  values' of ``dict[str, X]``; None for a plain value) and whether the field is such a dict, by name."""
  is_dict = typing.get_origin(t) is dict
  args = typing.get_args(t)[1:] if is_dict else typing.get_args(t) if isinstance(t, types.UnionType) else (t,)
  return next((a for a in args if isinstance(a, type) and dataclasses.is_dataclass(a)), None), is_dict


def typed(cls, data: dict):
  """A dataclass of this schema (cls) from a plain dict, checked as Hydra checks a composed config."""
  from omegaconf import OmegaConf

  return OmegaConf.to_object(OmegaConf.merge(OmegaConf.structured(cls), data))


def from_dict(data: dict) -> Config:
  """The typed config back from ``to_dict``'s output (as logged in a run's /run message)."""
  from omegaconf import OmegaConf

  return to_config(OmegaConf.merge(OmegaConf.structured(Config), data))
