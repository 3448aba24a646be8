"""The environments: what each robot is, observes, is rewarded for and dies of.

From "The Role of Modularity and Neuro-Regulation for the Production of Multiple Behaviors" (the study) and
its reference code (evorobotpy with pybullet's HopperBulletEnv / AntBulletEnv and the study's reward
changes), as docs/protocol.md states them.

An ``EnvSpec`` is data the host code reads to build the MuJoCo model and to fill the kernels' model
arguments (``warpevo.envs.layout`` reads the rest off the compiled model); adding an environment is one
MJCF file in models/ and one entry in ``ENVS``.
"""

from __future__ import annotations

import dataclasses
import math
from importlib import resources

import numpy as np

# The kinds an EnvSpec names; warpevo.kernels.torso and .reward make their constants from these.
ROOT_PLANAR = 0  # slide x, slide z, hinge y
ROOT_FREE = 1  # free joint
REWARD_HOPPER = 0
REWARD_ANT = 1

REWARD_VARIANTS = ("paper", "reference_code", "in_place")
"""paper and reference_code are the study's; in_place (Hopper only) goes beyond it (``reward_weights``)."""
BEHAVIOURS = 2
TORSO_OBS = 8  # the torso's observation values, before the joints' (docs/protocol.md, "Observation")
BEHAVIOUR_VALUE = 5.0  # the behaviour inputs: (5, 0) for behaviour 1, (0, 5) for behaviour 2


@dataclasses.dataclass(frozen=True)
class EnvSpec:
  """One robot and task. Lengths in metres, angles in radians."""

  name: str
  xml: str  # file in warpevo/envs/models
  root_kind: int
  torso: str  # body whose pose the observation and rewards use
  feet: tuple[str, ...]  # geoms whose floor contact is observed, in observation order
  z_fall: float  # episode ends when torso z <= z_fall
  pitch_limit: float  # ... or when |pitch| >= pitch_limit
  reward_kind: int
  terms: tuple[str, ...]  # reward terms, in the order the reward kernel computes them
  hidden: int  # the study's hidden layer size
  target: tuple[float, float] = (1000.0, 0.0)

  def model_xml(self) -> str:
    return resources.files("warpevo.envs.models").joinpath(self.xml).read_text()


HOPPER = EnvSpec(
  name="hopper",
  xml="hopper.xml",
  root_kind=ROOT_PLANAR,
  torso="torso",
  feet=("foot_geom",),
  z_fall=0.8,
  pitch_limit=1.0,
  reward_kind=REWARD_HOPPER,
  terms=("progress", "abs_progress", "jump", "displacement"),
  hidden=50,
)

ANT = EnvSpec(
  name="ant",
  xml="ant.xml",
  root_kind=ROOT_FREE,
  torso="torso",
  feet=("front_left_foot_geom", "front_right_foot_geom", "back_left_foot_geom", "back_right_foot_geom"),
  z_fall=0.26,
  pitch_limit=math.inf,
  reward_kind=REWARD_ANT,
  terms=("left", "right", "alive", "ctrl_sq", "at_limit"),
  hidden=100,
)

ENVS = {e.name: e for e in (HOPPER, ANT)}


def get_env(name: str) -> EnvSpec:
  if name not in ENVS:
    raise ValueError(f"unknown env {name!r}; valid choices: {', '.join(ENVS)}")
  return ENVS[name]


def variant_error(env: EnvSpec, variant: str) -> str | None:
  """Why ``variant`` is not a reward of ``env`` (one line naming the valid choices), or None."""
  valid = REWARD_VARIANTS if env.reward_kind == REWARD_HOPPER else tuple(v for v in REWARD_VARIANTS if v != "in_place")
  if variant in valid:
    return None
  return f"unknown env.reward_variant {variant!r} for {env.name}; valid choices: {', '.join(valid)}"


def reward_weights(env: EnvSpec, variant: str, dt: float, jump_weight: float = 2.0, displacement_weight: float = 1.0) -> np.ndarray:
  """Weights (behaviours, terms): the reward of a step is ``weights[behaviour] @ terms``.

  Hopper behaviour 1 (jump forward): progress. Behaviour 2 (jump in place):
  jump_weight·|Δh|/dt − 0.5·progress (paper, signed) or − 0.5·|progress| (reference code); in_place, beyond
  the study, is the paper's reward less displacement_weight·(distance from the episode's start), so a hop
  that drifts pays for every metre on every step (the paper's signed term instead pays for going backward).
  Ant behaviour 1/2 (45° left/right): step·cos(self_angle ∓ π/4) (paper); the reference code divides the
  step by dt and adds 0.01 − 0.01·mean(ctrl²) − 0.1·(joints at their limit).
  """
  problem = variant_error(env, variant)
  if problem:
    raise ValueError(problem)
  if env.reward_kind == REWARD_HOPPER:
    if variant == "reference_code":
      return np.array([[1.0, 0.0, 0.0, 0.0], [0.0, -0.5, jump_weight, 0.0]])
    penalty = displacement_weight if variant == "in_place" else 0.0
    return np.array([[1.0, 0.0, 0.0, 0.0], [-0.5, 0.0, jump_weight, -penalty]])
  if variant == "paper":
    return np.array([[1.0, 0.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0, 0.0]])
  return np.array([[1.0 / dt, 0.0, 0.01, -0.01, -0.1], [0.0, 1.0 / dt, 0.01, -0.01, -0.1]])
