"""The ``ttf`` case: time to fitness, settings trained for a fixed wall time, alone or side by side in one
batch, their curves saved."""

from __future__ import annotations

import time
from collections.abc import Iterable
from typing import Any

import numpy as np

from warpevo.conf import group_file
from warpevo.config import Config, ESConfig
from warpevo.trainer import Trainer

from .protocol import study_config
from .timing import emit

TTF_DEFAULTS: dict[str, Any] = {
  "es": ESConfig.name,
  "strategy": "paired",
  "network": "standard",
  "rank_within": ESConfig.rank_within,
  "lr_decay": ESConfig.lr_decay,
  "sigma": ESConfig.sigma,
  "batch": 1,
  "seed": Config.seed,
}
"""What a ttf setting trains unless told otherwise (the study's settings, one replication alone); a setting is
these keys with ``pairs`` and ``lr``. Case names and plot labels name only what differs from these."""


def es_own_settings(name: str) -> dict[str, Any]:
  """The settings an ES's conf/es file gives it beside its name (SNES: its mean's learning rate η_μ 1): what
  ``es=NAME`` sets, which a ttf setting keeps over ``--lr``."""
  return {k: v for k, v in group_file("es", name).items() if k != "name"}


def ttf_settings(product: Iterable[tuple], keys: tuple[str, ...]) -> list[dict[str, Any]]:
  """The settings of an option product (tuples of ``keys``' values), each ES's own settings over the options'
  (es_own_settings), each setting once, in order."""
  settings: list[dict[str, Any]] = []
  for values in product:
    s = dict(zip(keys, values, strict=True))
    s |= {k: v for k, v in es_own_settings(s["es"]).items() if k in s}
    if s not in settings:
      settings.append(s)
  return settings


def ttf_case(env_name: str, setting: dict[str, Any]) -> str:
  """A ttf setting's case name: the env, what differs from TTF_DEFAULTS, the pairs and the stepsize."""
  s, d = {**TTF_DEFAULTS, **setting}, TTF_DEFAULTS
  case = f"ttf.{env_name}" + "".join(f".{s[k]}" for k in ("es", "strategy", "network") if s[k] != d[k]) + f".pairs{s['pairs']}.lr{s['lr']:g}"
  case += "" if s["rank_within"] == d["rank_within"] else f".rank_{s['rank_within']}"
  case += "" if s["lr_decay"] == d["lr_decay"] else f".decay{s['lr_decay']:g}"
  return case + ("" if s["sigma"] == d["sigma"] else f".sigma{s['sigma']:g}") + ("" if s["batch"] == d["batch"] else f".batch{s['batch']}")


def ttf_config(env_name: str, setting: dict[str, Any], device: str) -> Config:
  """What a ttf setting trains: the study's protocol with the setting's ES, strategy, network and ES values,
  `batch` replications from its seed, and no step budget (the case stops on the clock)."""
  s = {**TTF_DEFAULTS, **setting}
  es = {k: s[k] for k in ("lr", "sigma", "rank_within", "lr_decay")}
  cfg = study_config(env_name, s["batch"], s["pairs"], device, strategy=s["strategy"], network=s["network"], name=s["es"], **es)
  cfg.seed = s["seed"]
  cfg.budget_steps = 10**12
  return cfg


def time_to_fitness(env_name: str, settings: list[dict[str, Any]], seconds: float, device: str, levels: list[float], curves: dict) -> None:
  """Trains every setting (ttf_config: `batch` replications each, seeds seed, seed + 1, …) side by side in one
  batch for `seconds` of wall time (after compiling); reports, per replication, the wall time at which its
  best post-evaluation fitness first reaches each level. Each replication trains as it would alone
  (tests/test_bench.py), so a batch of several seeds or settings gives their fitness per generation in fewer
  device-seconds than a run each, at the cost of a slower wall clock per generation: its times are a batch's,
  not one run's. Each replication's curve, one point per generation: (seconds, steps, best post-evaluation
  fitness or None, the generation's mean training return per behaviour)."""
  cfgs = [ttf_config(env_name, s, device) for s in settings]
  tr = Trainer(cfgs[0], device, joined=[(c, None) for c in cfgs[1:]])
  points: dict[int, list] = {rep.index: [] for rep in tr.reps}

  def record(done: list, t: float) -> None:
    for rep, generation in done:
      best = rep.state.best_post.fitness if np.isfinite(rep.state.best_post.fitness) else None
      points[rep.index].append((t, rep.state.steps, best, generation["returns_by_behaviour"]))

  first = tr.step()  # compiles and captures; counted as generation 1
  t0 = time.perf_counter()
  record(first, 0.0)
  t = 0.0
  while t < seconds:
    done = tr.step()
    t = time.perf_counter() - t0
    record(done, t)
  for setting, reps in zip(settings, tr.members, strict=True):
    case = ttf_case(env_name, setting)
    for rep in reps:
      name = case + ("" if rep.seed == TTF_DEFAULTS["seed"] else f".seed{rep.seed}")
      trained = rep.cfg  # what the replication trained (the curve's labels)
      curve = points[rep.index]
      curves[name] = {
        "es": trained.es.name,
        "pairs": trained.es.pairs,
        "lr": trained.es.lr,
        "strategy": trained.strategy.name,
        "network": trained.network.type,
        "rank_within": trained.es.rank_within,
        "lr_decay": trained.es.lr_decay,
        "sigma": trained.es.sigma,
        "batch": trained.replications,
        "seed": rep.seed,
        "worlds": tr.rollout.nworld,
        "curve": curve,
      }
      emit(name, "generations", rep.state.generation)
      emit(name, "best_post_fitness", rep.state.best_post.fitness)
      for level in levels:
        hit = next((c[0] for c in curve if c[2] is not None and c[2] >= level), np.inf)
        emit(name, f"s_to_{level:g}", hit)
