"""The environments: what each robot is, observes, is rewarded for and dies of.

A robot is data: an MJCF and a YAML. ``warpevo/conf/env/NAME.yaml`` (or a file of the user's own on Hydra's
search path) sets ``env.robot`` (``warpevo.config.RobotConfig``): its root joint, torso and feet, when an
episode ends, what it observes and, per reward variant and behaviour, the weights of reward terms drawn from
the library the reward computes (``TERM_KINDS``; docs/architecture.md, "Add a robot"). ``spec`` turns
that into ``EnvSpec``, the numbers the host code and the kernels read; ``warpevo.envs.layout`` reads the rest
off the compiled model. The study's Hopper and Ant (docs/protocol.md) are two such pairs.
"""

from __future__ import annotations

import dataclasses
import math
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from ..conf import group_file

ROOTS = ("planar", "free")
"""Root joints, a root's code its index (warpevo.kernels.torso): planar = slide x, slide z, hinge y (the
Hopper); free = a free joint (the Ant)."""
TERM_KINDS = ("progress", "abs_progress", "jump", "displacement", "heading", "alive", "ctrl_sq", "at_limit")
"""The reward terms the reward computes, a kind's code its index (warpevo/kernels/reward.py says what each is)."""
MAX_TERMS = 16
"""Reward terms a robot may name at most (the reward function's local vector)."""
OBSERVATION_BLOCKS = ("torso", "joints", "feet")
"""What an observation may hold, in the order a robot lists them; the two behaviour inputs always come last."""
CLASS_RULES = {
  "axis": ("forward", "in place", "backward", "falls"),
  "heading": ("commanded heading", "another heading", "stays", "falls"),
}
"""How warpevo.descriptors names an episode, and the classes each rule names, in the order tables list them."""
WEIGHT_SETTINGS = ("jump_weight", "displacement_weight")
"""env settings a reward weight may name (``-displacement_weight``), so that an override moves the weight."""
BEHAVIOURS = 2
TORSO_OBS = 8  # the torso block's values (docs/protocol.md, "Observation")
BEHAVIOUR_VALUE = 5.0  # the behaviour inputs: (5, 0) for behaviour 1, (0, 5) for behaviour 2
MODELS = resources.files("warpevo.envs.models")


@dataclasses.dataclass(frozen=True)
class Classes:
  """How episodes are named (warpevo.descriptors.classify)."""

  rule: str  # a key of CLASS_RULES
  commanded: tuple[str, str]  # the class each commanded behaviour asks for
  headings: tuple[float, float]  # heading rule: behaviour 1's and 2's headings, degrees left of +x

  @property
  def names(self) -> tuple[str, ...]:
    return CLASS_RULES[self.rule]


@dataclasses.dataclass(frozen=True)
class EnvSpec:
  """One robot and task as the host code and the kernels read it. Lengths in metres, angles in radians."""

  name: str
  mjcf: Path
  root_kind: int  # index into ROOTS
  torso: str  # body whose pose the observation and rewards use
  feet: tuple[str, ...]  # geoms whose floor contact is observed (and counts hops), in order
  fatal: tuple[bool, ...]  # per foot: its floor contact ends the episode as a fall
  z_fall: float  # the episode ends when torso z <= z_fall (−inf: never) ...
  pitch_limit: float  # ... or when |pitch| >= pitch_limit (inf: never)
  target: tuple[float, float]
  observation: tuple[str, ...]  # OBSERVATION_BLOCKS, in observation order
  terms: tuple[str, ...]  # reward terms' names, in the order the reward computes them
  term_kinds: tuple[int, ...]  # index into TERM_KINDS, per term
  term_angles: tuple[float, ...]  # heading terms: the direction rewarded (radians)
  weight_table: tuple[tuple[tuple[float, bool], ...], ...]  # (BEHAVIOURS, terms): (value, divided by dt)
  classes: Classes

  def weights(self, dt: float) -> np.ndarray:
    """(BEHAVIOURS, terms): the reward of a step is ``weights[behaviour] @ terms``."""
    return np.array([[v / dt if per_dt else v for v, per_dt in row] for row in self.weight_table])


@cache
def builtin(name: str) -> dict:
  """warpevo/conf/env/NAME.yaml as a dict (its env, network, ... keys)."""
  return group_file("env", name)


def builtin_hidden(name: str) -> int:
  """The hidden layer size NAME.yaml sets (the study's per robot), else NetworkConfig's default."""
  from ..config import NetworkConfig

  return int(builtin(name).get("network", {}).get("hidden", NetworkConfig.hidden))


def robot_of(env_cfg) -> Any:
  """env_cfg's robot (a RobotConfig), or, when it names none (a log from before robots were data, a
  Config built in code), the package's robot of that name."""
  if env_cfg.robot is not None:
    return env_cfg.robot
  from ..config import RobotConfig, typed

  return typed(RobotConfig, builtin(env_cfg.name)["env"]["robot"])


def _one_of(value, valid, what: str, where: str = "") -> int:
  """value's index in valid, else ValueError: ``unknown WHAT 'value'[ WHERE]; valid choices: ...``."""
  if value not in valid:
    raise ValueError(f"unknown {what} {value!r}{' ' + where if where else ''}; valid choices: {', '.join(valid)}")
  return list(valid).index(value)


def _weight(value, env_cfg, where: str) -> tuple[float, bool]:
  """A weight as written in a robot's rewards: a number, ``[-]SETTING`` (WEIGHT_SETTINGS) or ``NUMBER/dt``."""
  if isinstance(value, (int, float)) and not isinstance(value, bool):
    return float(value), False
  text = str(value).strip()
  sign, name = (-1.0, text[1:]) if text.startswith("-") else (1.0, text)
  if name in WEIGHT_SETTINGS:
    return sign * float(getattr(env_cfg, name)), False
  if text.endswith("/dt"):
    try:
      return float(text[: -len("/dt")]), True
    except ValueError:
      pass
  raise ValueError(f"bad reward weight {value!r} at {where}; valid: a number, NUMBER/dt or [-]{'|'.join(WEIGHT_SETTINGS)}")


def spec(env_cfg) -> EnvSpec:
  """The EnvSpec of an EnvConfig: its robot, its reward_variant's weights resolved against its settings.
  A bad robot or variant raises ValueError naming the bad value and the valid choices."""
  robot = robot_of(env_cfg)
  feet = tuple(robot.feet)
  for f in robot.fatal_contacts:
    _one_of(f, feet, "env.robot.fatal_contacts entry")
  for block in robot.observation:
    _one_of(block, OBSERVATION_BLOCKS, "env.robot.observation block")
  terms = tuple(robot.terms)
  if not 0 < len(terms) <= MAX_TERMS:
    raise ValueError(f"env.robot.terms has {len(terms)} terms; a robot has 1 to {MAX_TERMS}")
  kinds = tuple(_one_of(t.kind, TERM_KINDS, f"env.robot.terms.{n}.kind") for n, t in robot.terms.items())
  _one_of(env_cfg.reward_variant, tuple(robot.rewards), "env.reward_variant", f"for {env_cfg.name}")
  rows = robot.rewards[env_cfg.reward_variant]
  where = f"env.robot.rewards.{env_cfg.reward_variant}"
  if len(rows) != BEHAVIOURS:
    raise ValueError(f"{where} has {len(rows)} behaviours' rewards; it needs {BEHAVIOURS}")
  table = []
  for b, row in enumerate(rows):
    for n in row:
      _one_of(n, terms, "reward term", f"in {where}[{b}]")
    table.append(tuple(_weight(row[n], env_cfg, f"{where}[{b}].{n}") if n in row else (0.0, False) for n in terms))
  classes = _classes(robot.classes)
  return EnvSpec(
    name=env_cfg.name,
    mjcf=mjcf_path(robot.mjcf),
    root_kind=_one_of(robot.root, ROOTS, "env.robot.root"),
    torso=robot.torso,
    feet=feet,
    fatal=tuple(f in robot.fatal_contacts for f in feet),
    z_fall=-math.inf if robot.z_fall is None else float(robot.z_fall),
    pitch_limit=math.inf if robot.pitch_limit is None else float(robot.pitch_limit),
    target=(float(robot.target[0]), float(robot.target[1])),
    observation=tuple(robot.observation),
    terms=terms,
    term_kinds=kinds,
    term_angles=tuple(math.radians(t.angle_deg) for t in robot.terms.values()),
    weight_table=tuple(table),
    classes=classes,
  )


def _classes(cfg) -> Classes:
  """A ClassesConfig checked: the heading rule commands its headings, the axis rule two of its classes."""
  _one_of(cfg.rule, tuple(CLASS_RULES), "env.robot.classes.rule")
  if len(cfg.commanded) != BEHAVIOURS or len(cfg.headings) != BEHAVIOURS:
    raise ValueError(f"env.robot.classes needs {BEHAVIOURS} commanded classes and {BEHAVIOURS} headings, one per behaviour")
  if cfg.rule == "heading":
    return Classes(cfg.rule, ("commanded heading", "commanded heading"), (float(cfg.headings[0]), float(cfg.headings[1])))
  for c in cfg.commanded:
    _one_of(c, CLASS_RULES["axis"][:3], "env.robot.classes.commanded class", "for rule axis")
  return Classes(cfg.rule, (cfg.commanded[0], cfg.commanded[1]), (float(cfg.headings[0]), float(cfg.headings[1])))


def mjcf_path(mjcf: str) -> Path:
  """A robot's MJCF file: an absolute path as it is, a bare name from warpevo/envs/models."""
  path = Path(mjcf)
  if not path.is_absolute():
    path = Path(str(MODELS.joinpath(mjcf)))
  if not path.is_file():
    models = sorted(p.name for p in MODELS.iterdir() if p.name.endswith(".xml"))
    raise ValueError(f"env.robot.mjcf {mjcf!r} is not a file; valid: an absolute path, one relative to a search path's env/ folder, or {', '.join(models)}")
  return path


def locate(env_cfg, search_dirs: list[str]):
  """env_cfg with a robot's MJCF given relative to one of Hydra's search paths (``<dir>/env/``, where its
  YAML is) made absolute, so that the run (and its log) reads it from anywhere."""
  robot = env_cfg.robot
  if robot is None or Path(robot.mjcf).is_absolute():
    return env_cfg
  for d in search_dirs:
    candidate = Path(d, "env", robot.mjcf)
    if candidate.is_file():
      return dataclasses.replace(env_cfg, robot=dataclasses.replace(robot, mjcf=str(candidate.resolve())))
  return env_cfg
