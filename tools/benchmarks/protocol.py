"""The study's protocol timed: the ``study`` case (early generations, where the time goes) and the
``steady`` case (replications resumed late in a run, their episodes long)."""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from warpevo import envs, resume
from warpevo.config import Config, EnvConfig, StrategyConfig, from_dict
from warpevo.rollout import Timing
from warpevo.trainer import Runner, Trainer

from .timing import emit, stage_costs


def study_config(env_name: str, replications: int, pairs: int, device: str, strategy: str = "paired", network: str = "standard", **es) -> Config:
  """The study's protocol (strategy 2 unless `strategy` says otherwise, 500-step episodes) with R
  replications and `pairs` pairs."""
  cfg = Config(env=EnvConfig(name=env_name), strategy=StrategyConfig(name=strategy), replications=replications, device=device)
  cfg.network = dataclasses.replace(cfg.network, type=network, hidden=envs.builtin_hidden(env_name))
  cfg.es = dataclasses.replace(cfg.es, pairs=pairs, **es)
  return cfg


def _summed(trainers: list[Trainer]) -> tuple[dict[str, float], Timing]:
  """The trainers' host clocks (Trainer.wall, Rollout.timing), summed."""
  wall = {k: sum(t.wall[k] for t in trainers) for k in trainers[0].wall}
  timing = Timing(**{f.name: sum(getattr(t.rollout.timing, f.name) for t in trainers) for f in dataclasses.fields(Timing)})
  return wall, timing


def study(
  replications: int,
  device: str,
  generations: int,
  env_name: str,
  pairs: int,
  steps: int,
  repeats: int,
  check_every: int,
  streams: int,
  overlap: bool | None = None,
) -> None:
  """Wall time per generation (per replication) over at least `generations` generations of every
  replication after the first (which compiles), and where that time goes (one stream: the fractions need
  a single rollout's stage costs)."""
  case = f"study.{env_name}.R{replications}" + ("" if pairs == 20 else f".pairs{pairs}") + f".k{check_every}" + ("" if streams == 1 else f".s{streams}")
  case += {None: "", True: ".overlap", False: ".no_overlap"}[overlap]
  cfg = study_config(env_name, replications, pairs, device)
  cfg.rollout.check_every, cfg.rollout.streams, cfg.rollout.overlap = check_every, streams, overlap
  t0 = time.perf_counter()
  tr = Runner(cfg, device)
  while min(r.state.generation for r in tr.reps) < 1:  # compiles and captures every trainer's graph
    tr.step()
  emit(case, "compile_s", time.perf_counter() - t0)
  wall0, timing0 = _summed(tr.trainers)
  t0 = time.perf_counter()
  steps0, gens0 = sum(r.state.steps for r in tr.reps), sum(r.state.generation for r in tr.reps)
  target = min(r.state.generation for r in tr.reps) + generations
  while min(r.state.generation for r in tr.reps) < target:  # replications keep their own pace
    tr.step()
  gens = (sum(r.state.generation for r in tr.reps) - gens0) / replications  # per replication, on average
  wall = (time.perf_counter() - t0) / gens
  steps_gen = (sum(r.state.steps for r in tr.reps) - steps0) / gens / replications
  emit(case, "worlds", tr.nworld)
  emit(case, "s_per_generation", wall)
  emit(case, "steps_per_generation_per_replication", steps_gen)
  emit(case, "steps_per_s", steps_gen * replications / wall)
  emit(case, "projected_s_to_50M", 50e6 / steps_gen * wall)
  # Where a generation's time goes: host phases from the trainer's and the rollout's clocks; the device
  # stages from each stage's cost at this nworld (timed alone) × the control steps launched.
  wall1, t = _summed(tr.trainers)
  control_steps = (t.control_steps - timing0.control_steps) / gens
  emit(case, "control_steps_per_generation", control_steps)
  if streams > 1:
    return
  cost = stage_costs(tr.trainers[0].rollout, device, steps, repeats)
  parts = {
    "physics": control_steps * cost["physics"],
    "policy": control_steps * cost["policy"],
    "obs_reward_termination": control_steps * (cost["outcome"] + cost["feet_contact"]),
  }
  episodes = (t.episodes - timing0.episodes) / gens
  parts["launch_and_sync"] = episodes - sum(parts.values())
  parts["transfer"] = (t.upload - timing0.upload + t.readback - timing0.readback) / gens
  parts["es_numpy"] = (wall1["prepare"] - wall0["prepare"] + wall1["consume"] - wall0["consume"]) / gens
  parts["python_other"] = wall - episodes - parts["transfer"] - parts["es_numpy"]
  emit(case, "ms_per_control_step", 1e3 * episodes / control_steps)
  for name, sec in parts.items():
    emit(case, f"fraction.{name}", sec / wall)


def steady(run_dir: str, replications: int, device: str, generations: int) -> None:
  """The study's protocol in steady state: R replications, each restored from the last checkpoint of one of
  the run's replications (in turn: replication k from the run's k mod n; one restored twice draws its own
  noise from a fresh RNG), their budgets lifted, trained for at least `generations` generations each after
  the first (which compiles). A checkpoint late in a run carries its long episodes, which early
  generations (the ``study`` case) do not have."""
  from warpevo import checkpoint

  records = [rec for _, rec in sorted(resume.load(run_dir, who="--run").items())]
  cfg = from_dict(records[0].config)
  cfg.replications, cfg.budget_steps, cfg.max_generations, cfg.device = replications, 10**12, None, device
  case = f"steady.{cfg.env.name}.R{replications}"
  tr = Runner(cfg, device)
  for k, rep in enumerate(tr.reps):
    rep.restore(checkpoint.from_message(records[k % len(records)].checkpoints[-1], rep.state))
    rep.state.training = True
    if k >= len(records):
      rep.state.rng = np.random.default_rng(rep.seed)
  emit(case, "restored_from_generation", float(np.mean([r.state.generation for r in tr.reps])))
  t0 = time.perf_counter()
  first = [r.state.generation for r in tr.reps]
  while min(r.state.generation - g for r, g in zip(tr.reps, first, strict=True)) < 1:
    tr.step()
  emit(case, "compile_s", time.perf_counter() - t0)
  t0 = time.perf_counter()
  steps0, gens0 = sum(r.state.steps for r in tr.reps), sum(r.state.generation for r in tr.reps)
  target = [r.state.generation + generations for r in tr.reps]
  while any(r.state.generation < g for r, g in zip(tr.reps, target, strict=True)):
    tr.step()
  wall = time.perf_counter() - t0
  gens = (sum(r.state.generation for r in tr.reps) - gens0) / replications
  steps = sum(r.state.steps for r in tr.reps) - steps0
  emit(case, "worlds", tr.nworld)
  emit(case, "s_per_generation", wall / gens)
  emit(case, "steps_per_generation_per_replication", steps / gens / replications)
  emit(case, "steps_per_s", steps / wall)
