"""What an episode's robot did, in numbers and in words: behaviour descriptors and behaviour classes.

``describe`` turns the per-episode sums that ``warpevo/kernels/descriptors.py`` accumulates on the device into named
values, one array per name (nworld,):

- ``dx``, ``dy`` (m): the torso's net displacement; ``distance`` (m) its length; ``heading`` (degrees) its
  direction, atan2(dy, dx), 0 along +x (where each robot faces at the reset), positive to the left.
- ``yaw`` (degrees): the torso's yaw at the episode's end (where it faces; the Ant's rewards are relative to it).
- ``path`` (m): distance travelled along the torso's (x, y) path.
- ``height_mean``, ``height_max`` (m): the torso's height above its start (the max is ≥ 0: the start counts).
- ``hops``: flight phases, steps on which no foot touched the floor after one on which a foot did.
- ``tilt_mean`` (degrees): mean |pitch| (the Hopper) or |roll| (the Ant).
- ``length`` (control steps) and ``reason`` (``warpevo.rollout.REASONS``) of the episode.

``classify`` names what each episode did by the rule its robot names (``env.robot.classes``), fixed before
any result was read (docs/behaviours.md argues each threshold from the robots' size and the episode's length):

- axis (the Hopper, Walker2d, HalfCheetah): ``falls`` if the episode ended by a fall; else ``in place`` if
  |dx| < PLACE_RADIUS, else ``forward`` or ``backward`` by the sign of dx.
- heading (the Ant): ``falls`` if it ended by a fall; else ``stays`` if distance < PLACE_RADIUS; else
  ``commanded heading`` if the heading is within HEADING_TOLERANCE of the commanded one (the robot's
  ``headings``: +45° for behaviour 1, −45° for behaviour 2), else ``another heading``.
"""

from __future__ import annotations

import numpy as np

from .envs import Classes
from .kernels import descriptors as k
from .rollout import REASONS

MEASURES = ("dx", "dy", "distance", "heading", "yaw", "path", "height_mean", "height_max", "hops", "tilt_mean")
"""What an episode's robot did, each a number to average over episodes."""
NAMES = (*MEASURES, "length", "reason")
PLACE_RADIUS = 1.0
"""m: net displacement under which a robot counts as staying where it started (docs/behaviours.md)."""
HEADING_TOLERANCE = 22.5
"""Degrees either side of the commanded heading: half the 45° between a commanded heading and the x axis."""


def describe(raw: np.ndarray, lengths: np.ndarray, reasons: np.ndarray) -> dict[str, np.ndarray]:
  """raw (n, NDESC): warpevo/kernels/descriptors.py's rows; lengths, reasons (n,) the episodes' (RolloutResult)."""
  raw = np.asarray(raw, dtype=np.float64)
  steps = np.maximum(np.asarray(lengths), 1)
  dx, dy = raw[:, k.LAST_X] - raw[:, k.START_X], raw[:, k.LAST_Y] - raw[:, k.START_Y]
  return {
    "dx": dx,
    "dy": dy,
    "distance": np.hypot(dx, dy),
    "heading": np.degrees(np.arctan2(dy, dx)),
    "yaw": np.degrees(raw[:, k.YAW]),
    "path": raw[:, k.PATH],
    "height_mean": raw[:, k.HEIGHT_SUM] / steps,
    "height_max": raw[:, k.HEIGHT_MAX],
    "hops": raw[:, k.HOPS].astype(int),
    "tilt_mean": np.degrees(raw[:, k.TILT_SUM] / steps),
    "length": np.asarray(lengths, dtype=int),
    "reason": np.asarray(reasons, dtype=int),
  }


def classify(classes: Classes, behaviour: np.ndarray, d: dict[str, np.ndarray]) -> np.ndarray:
  """(n,) class names (classes.names) of episodes described by d (``describe``), commanded ``behaviour``
  (n,) 0 or 1."""
  fell = d["reason"] == REASONS.index("fell")
  if classes.rule == "axis":
    moved = np.where(d["dx"] > 0, "forward", "backward")
    named = np.where(np.abs(d["dx"]) < PLACE_RADIUS, "in place", moved)
  else:
    commanded = np.asarray(classes.headings)[np.asarray(behaviour)]
    off = np.abs((d["heading"] - commanded + 180.0) % 360.0 - 180.0)
    walked = np.where(off <= HEADING_TOLERANCE, "commanded heading", "another heading")
    named = np.where(d["distance"] < PLACE_RADIUS, "stays", walked)
  return np.where(fell, "falls", named).astype(object)


def summary(classes: Classes, behaviour: np.ndarray, d: dict[str, np.ndarray]) -> list[dict]:
  """Per commanded behaviour (a list of two): each descriptor's mean (length and reason left out) and the
  episodes of each class; what the log keeps of a batch of episodes."""
  named = classify(classes, behaviour, d)
  out = []
  for b in range(2):
    m = np.asarray(behaviour) == b
    means = {name: float(np.mean(d[name][m])) if m.any() else None for name in MEASURES}
    out.append({"means": means, "classes": {c: int(np.sum(named[m] == c)) for c in classes.names}})
  return out
