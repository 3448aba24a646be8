"""Benchmarks: raw MJWarp stepping vs warpevo's full rollout, and the study's generation time.

Prints ``case.metric value`` lines. Cases:
- ``throughput``: per env and nworld, control steps (policy + obs + reward + termination + substeps ×
  physics) per second against raw MJWarp (substeps × mjw.step on the same data from the same reset states,
  with the controls the rollout applied replayed: the same trajectories), both captured as graphs of the
  same length. Termination is disabled for this case (every world stays live), so the ratio compares equal
  physics work.
  Each stage of the control step is also timed alone (``stage.*``: the per-stage tree, µs per world-step),
  and the kernel launches per control step are counted (``launches_per_control_step``, ``us_per_launch``).
  The launch floor: as many launches of a kernel with no work, one thread per world, captured and replayed
  the same way (``noop_ms_per_control_step``); ``launch_share`` is its fraction of the control step, the rest
  is the work inside the kernels.
- ``study``: wall time per generation at the study's population for R replications side by side, and the
  fraction of it spent in physics, policy, the other kernels, launches/syncs, transfers, numpy ES, Python
  (``--streams S``: the replications split into S batches on S CUDA streams; ``--overlap on off``: with and
  without launching ahead of the host's ES steps; with it the fractions overlap and no longer add up).
- ``steady``: the same protocol later in training: R replications resumed from the checkpoints of a run
  (``--run``), whose episodes are as long as that run's are by then; steps per second of training.
- ``streams``: K rollouts of nworld worlds, each on its own CUDA stream, all launched before any is waited
  for, against one alone: how far small batches overlap on one GPU (``--streams K``).
- ``solver``: a run's trained policies (each replication's best post-evaluation policy) under several
  ``physics.iterations`` (and ``--ls-iterations``: line-search) caps: MJWarp's solver loop runs until every world has converged, so the slowest
  world sets the iterations of all; per cap, the iterations run per substep, the launches and ms per control
  step, and the policies' returns on the same initial conditions against the first cap (does the cap keep
  the behaviours?).
- ``ttf``: time to fitness — one replication with P pairs trained for a fixed wall time; when its best
  post-evaluation fitness first reaches each of ``--levels`` (by default the level the study's protocol
  reaches in warpevo's physics, 889.8, and the paper's two means; ``--curves`` saves the curves, with each
  generation's training return per behaviour; ``--plot`` draws them). Strategy 2 and the standard network
  at σ 0.02, seed 1, a constant stepsize, centered ranks over every candidate, unless ``--strategy``, ``--network``, ``--sigma``,
  ``--seed``, ``--rank-within``, ``--lr-decay`` say otherwise.
  ``--es`` names the algorithms (each with what its conf/es file sets: SNES keeps its η_μ 1 over ``--lr``).
  ``--batch R`` trains R seeds from each ``--seed`` side by side, each as it would alone, and
  ``--together`` every setting of the options' product in one batch: many seeds' fitness per generation in
  one run's device time, on a batch's slower clock (the ``throughput`` case at the batch's worlds and at
  one run's tells how much slower). ``--table`` tabulates saved
  curves per setting and seed (fitness at ``--at`` generations and at the end, when behaviour 2 leaves the
  fall, Mann–Whitney U between settings), as BENCHMARKS.md's ttf tables show them.
Compile time is reported apart (``*.compile_s``). Every option is checked before any case runs.

  python tools/bench.py --case throughput --env hopper ant --nworld 1024 8192
  python tools/bench.py --case study --replications 1 11 22 64 --generations 5
  python tools/bench.py --case solver --run runs/h11 --iterations 10 4 3 2 --episodes 20
  python tools/bench.py --case ttf --pairs 256 1024 4096 --lr 0.03 --seconds 60 --curves ttf.json
  python tools/bench.py --case ttf --es openai snes --batch 10 --together --seconds 300 --curves es.json
  python tools/bench.py --table ttf.json --at 20 40 60
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import functools
import itertools
import json
import time
from collections.abc import Iterable
from typing import Any

import numpy as np
import warp as wp
from scipy import stats

from warpevo import envs, resume
from warpevo.conf import group_file
from warpevo.config import (
  NETWORK_TYPES,
  RANK_WITHIN,
  Config,
  EnvConfig,
  ESConfig,
  NetworkConfig,
  PhysicsConfig,
  RolloutConfig,
  StrategyConfig,
  from_dict,
  validate,
)
from warpevo.device import resolve
from warpevo.envs.layout import policy_network
from warpevo.es import ALGORITHMS
from warpevo.kernels.noop import noop
from warpevo.policies import PolicyEpisodes, best_policies
from warpevo.rollout import Rollout, Timing
from warpevo.step import OVERFLOW_MASK
from warpevo.strategies import STRATEGIES
from warpevo.trainer import Runner, Trainer


def emit(case: str, metric: str, value: float) -> None:
  print(f"{case}.{metric} {value:.6g}", flush=True)


def _timed_graph(fn, device: str, steps: int, repeats: int, before=None) -> float:
  """Seconds per call of fn, captured as one graph of `steps` calls (as the rollout runs them); `before`
  runs untimed (eagerly) ahead of every replay."""
  with wp.ScopedDevice(device):
    with wp.ScopedCapture() as cap:
      for _ in range(steps):
        fn()
    best = np.inf
    for i in range(repeats + 1):  # the first replay warms up
      if before is not None:
        before()
      wp.synchronize_device(device)
      t0 = time.perf_counter()
      wp.capture_launch(cap.graph)
      wp.synchronize_device(device)
      if i > 0:
        best = min(best, time.perf_counter() - t0)
  return best / steps


def stage_costs(r: Rollout, device: str, steps: int, repeats: int) -> dict[str, float]:
  """Seconds per control step of each stage of r's control step, each timed alone as a graph."""
  return {name: _timed_graph(fn, device, steps, repeats) for name, fn in r.step.stages().items()}


@contextlib.contextmanager
def counted_launches():
  """Counts the kernel launches (``wp.launch``/``wp.launch_tiled`` of non-empty dims) made inside the block,
  MJWarp's included: yields a one-element list holding the count."""
  count, originals = [0], {name: getattr(wp, name) for name in ("launch", "launch_tiled")}

  def counting(original):
    def launch(kernel, *args, **kwargs):
      count[0] += int(np.prod(kwargs.get("dim", args[0] if args else 0))) > 0
      return original(kernel, *args, **kwargs)

    return launch

  for name, original in originals.items():
    setattr(wp, name, counting(original))
  try:
    yield count
  finally:
    for name, original in originals.items():
      setattr(wp, name, original)


def live_rollout(env_name: str, nworld: int, device: str, check_every: int, seed: int = 0) -> Rollout:
  """A rollout with termination off (every world stays live), reset with random policies around a fresh
  initialisation: equal physics work in every world and every step."""
  env_cfg = EnvConfig(name=env_name, max_steps=10**9)
  env = dataclasses.replace(envs.spec(env_cfg), z_fall=-1e9, pitch_limit=1e9)
  pcfg = PhysicsConfig()
  net = policy_network(env, pcfg, NetworkConfig(hidden=envs.builtin_hidden(env_name)))
  r = Rollout(env, env_cfg, pcfg, net, nworld, device, RolloutConfig(check_every=check_every))
  rng = np.random.default_rng(seed)
  seeds = np.arange(nworld)
  r.reset(net.init(rng) + 0.02 * rng.standard_normal((nworld, net.nparam)), seeds % 2, seeds, seeds, action_noise=0.01)
  wp.synchronize_device(device)  # the reset ran on the rollout's stream; the throughput case launches on the default one
  return r


def throughput(env_name: str, nworld: int, device: str, steps: int, repeats: int) -> None:
  case = f"throughput.{env_name}.n{nworld}"
  t0 = time.perf_counter()
  r = live_rollout(env_name, nworld, device, steps)
  L = r.layout
  # One untimed pass records the controls the policy applies at every step (and compiles).
  ctrl_log = wp.zeros((steps, nworld, L.nact), dtype=wp.float32, device=device)
  # It also counts the kernels launched per control step (MJWarp's solver loop runs its data-dependent
  # iterations): at small batches each costs a near-fixed latency, which sets the floor of a control step.
  with wp.ScopedDevice(device), counted_launches() as launches:
    for t in range(steps):
      r.step.run()
      wp.copy(ctrl_log[t], r.d.ctrl)
    wp.synchronize_device(device)
  emit(case, "compile_s", time.perf_counter() - t0)

  # Both timed graphs start each replay from the same reset states (reset untimed). The rollout runs its
  # control steps; raw MJWarp runs substeps × mjw.step per control step with the rollout's recorded
  # controls copied in: the same trajectories (the same contacts and solver iterations), without
  # warpevo's kernels.
  def rollout_steps():
    for _ in range(steps):
      r.step.run()

  def raw_steps():
    for t in range(steps):
      wp.copy(r.d.ctrl, ctrl_log[t])
      r.step.physics()

  sec_rollout = _timed_graph(rollout_steps, device, 1, repeats, before=r.start) / steps
  sec_raw = _timed_graph(raw_steps, device, 1, repeats, before=r.start) / steps
  emit(case, "raw_control_steps_per_s", nworld / sec_raw)
  emit(case, "raw_ms_per_control_step", 1e3 * sec_raw)
  emit(case, "raw_physics_steps_per_s", nworld * r.step.substeps / sec_raw)
  emit(case, "rollout_control_steps_per_s", nworld / sec_rollout)
  emit(case, "us_per_world_step", 1e6 * sec_rollout / nworld)
  emit(case, "ratio", sec_raw / sec_rollout)
  emit(case, "launches_per_control_step", launches[0] / steps)
  emit(case, "us_per_launch", 1e6 * sec_rollout * steps / launches[0])
  flags = wp.zeros(nworld, dtype=int, device=device)
  per_step = round(launches[0] / steps)

  def noop_launches():
    for _ in range(per_step):
      wp.launch(noop, dim=nworld, inputs=[flags])

  sec_noop = _timed_graph(noop_launches, device, steps, repeats)
  emit(case, "noop_ms_per_control_step", 1e3 * sec_noop)
  emit(case, "launch_share", sec_noop / sec_rollout)
  # The per-stage tree: each stage timed alone. Physics alone continues from the last state with the last
  # controls held — the baseline of the earliest runs in BENCHMARKS.md's history; held controls let MJWarp's solver converge in
  # fewer iterations, so that baseline is cheaper than the physics the rollout runs.
  stages = stage_costs(r, device, steps, repeats)
  emit(case, "ratio_held_controls", stages["physics"] / sec_rollout)
  for name, sec in stages.items():
    emit(case, f"stage.{name}.us_per_world_step", 1e6 * sec / nworld)
  overflow = int(np.count_nonzero(r.d.overflow.numpy() & OVERFLOW_MASK))
  emit(case, "overflow_worlds", overflow)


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


def streams_overlap(env_name: str, nworld: int, k: int, device: str, chunks: int = 20, repeats: int = 3) -> None:
  """ms per control step of one rollout alone and of k rollouts on k streams side by side (termination
  off: every world live), and the throughput gain k · alone / together."""
  case = f"streams.{env_name}.n{nworld}.K{k}"
  rollouts = [live_rollout(env_name, nworld, device, 10, seed=i) for i in range(k)]
  for r in rollouts:
    r.advance()  # captures

  def seconds(rs: list[Rollout]) -> float:
    best = np.inf
    for _ in range(repeats + 1):  # the first warms up
      t0 = time.perf_counter()
      for _ in range(chunks):
        for r in rs:
          r.launch()
        for r in rs:
          r.wait()
      best = min(best, time.perf_counter() - t0)
    return best

  alone, together = seconds(rollouts[:1]), seconds(rollouts)
  steps = chunks * rollouts[0].chunk
  emit(case, "ms_per_control_step_alone", 1e3 * alone / steps)
  emit(case, "ms_per_control_step_together", 1e3 * together / steps)
  emit(case, "throughput_gain", k * alone / together)


def _append_solver_loop(r: Rollout, loops: list[int]) -> None:
  """Appends the most solver iterations any world took in r's last substep: MJWarp's solver loop runs until
  the last world converges or the cap."""
  loops.append(int(r.read(r.d.solver_niter)[0].max()))


def solver(run_dir: str, iterations: list[int], episodes: int, device: str, seed: int = 0, ls_iterations: list[int] | None = None) -> None:
  """Each policy of the run, `episodes` episodes per behaviour on initial conditions drawn from `seed`,
  under each (``physics.iterations``, ``physics.ls_iterations``) cap pair of `iterations` × `ls_iterations`
  (the run's own line-search cap when None); the first pair is the baseline the others' returns are
  compared with. ``ls_limit_fraction``: the episodes in which the line search hit its cap at least once."""
  cfg, net, best = best_policies(run_dir)
  env = envs.spec(cfg.env)
  batch = PolicyEpisodes.build(best, episodes, seed)
  policy, behaviour, n = batch.policy, batch.behaviour, len(batch.policy)
  baseline = None
  for cap, ls_cap in itertools.product(iterations, ls_iterations or [cfg.physics.ls_iterations]):
    case = f"solver.{cfg.env.name}.it{cap}" + ("" if ls_cap == cfg.physics.ls_iterations else f".ls{ls_cap}")
    physics_cfg = dataclasses.replace(cfg.physics, iterations=cap, ls_iterations=ls_cap)
    r = Rollout(env, cfg.env, physics_cfg, net, n, device, cfg.rollout, ngroup=batch.npolicy)
    loops: list[int] = []  # one eager pass counts the launches and the solver loop's iterations
    r.step.after_substep, r.use_graph = functools.partial(_append_solver_loop, r, loops), False
    with counted_launches() as launches:
      r.evaluate(*batch.args, action_noise=cfg.network.action_noise)
    control_steps = r.timing.control_steps
    r.step.after_substep, r.use_graph = None, cfg.rollout.graph
    r.evaluate(*batch.args, action_noise=cfg.network.action_noise)  # captures
    r.timing = Timing()
    t0 = time.perf_counter()
    res = r.evaluate(*batch.args, action_noise=cfg.network.action_noise)
    sec = time.perf_counter() - t0
    emit(case, "solver_loop_iterations_per_substep", float(np.mean(loops)))
    emit(case, "launches_per_control_step", launches[0] / control_steps)
    emit(case, "ms_per_control_step", 1e3 * sec / r.timing.control_steps)
    for b in range(envs.BEHAVIOURS):
      emit(case, f"return_behaviour{b + 1}", float(res.returns[behaviour == b].mean()))
    emit(case, "failed_episodes", int(res.failed.sum()))
    emit(case, "ls_limit_fraction", float(res.ls_limit.mean()))
    if baseline is None:
      baseline = res.returns
      continue
    # Paired over the same initial conditions; a chaotic system makes single episodes diverge, so the
    # question is whether the returns shift on the whole and per policy and behaviour.
    diff = res.returns - baseline
    cells = [diff[(policy == p) & (behaviour == b)].mean() for p in range(batch.npolicy) for b in range(envs.BEHAVIOURS)]
    emit(case, "mean_return_diff", float(diff.mean()))
    emit(case, "max_abs_cell_diff", float(np.max(np.abs(cells))))
    emit(case, "wilcoxon_p", float(stats.wilcoxon(res.returns, baseline).pvalue) if np.any(diff != 0) else 1.0)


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
_TTF_LABELS = {"es": "{}", "strategy": "{}", "network": "{}", "rank_within": "ranks within {}"}
"""How a setting's name (_ttf_setting) words the choices it names only where they differ from the defaults."""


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


def plot_curves(curves_json: str, png: str) -> list[str]:
  """Best post-evaluation fitness against wall time, one line per seed and one colour per setting (named as
  --table names it, with its seeds' count); returns the legend's labels. The levels are dashed."""
  import matplotlib

  matplotlib.use("Agg")
  import matplotlib.pyplot as plt

  with open(curves_json) as f:
    data = json.load(f)
  settings: dict[str, list[dict]] = {}
  for run in data["runs"].values():
    settings.setdefault(_ttf_setting(run), []).append(run)
  fig, ax = plt.subplots(figsize=(7, 4.5))
  labels = []
  for i, (setting, runs) in enumerate(settings.items()):
    worlds = sorted({run["worlds"] for run in runs})
    labels.append(f"{setting} ({'/'.join(map(str, worlds))} worlds, {len(runs)} seed{'s' * (len(runs) > 1)})")
    for j, run in enumerate(runs):
      c = [p for p in run["curve"] if p[2] is not None]
      ax.plot([p[0] for p in c], [p[2] for p in c], color=f"C{i}", lw=1.2, label=labels[-1] if j == 0 else None)
  for level in data["levels"]:
    ax.axhline(level, color="grey", lw=0.8, ls="--")
    ax.text(1.0, level, f" {level:g}", transform=ax.get_yaxis_transform(), va="center", fontsize=7, color="grey")
  ax.set_xlabel("wall time after compile (s)")
  ax.set_ylabel("best post-evaluation fitness")
  ax.set_title(f"{data['env']} — {data['device']}", fontsize=9)
  ax.legend(fontsize=8, loc="upper left")
  fig.tight_layout()
  fig.savefig(png, dpi=120)
  plt.close(fig)
  return labels


def _ttf_setting(run: dict) -> str:
  """A curve's setting: what it trained, less the seed and the batch it trained in."""
  run = {**TTF_DEFAULTS, **run}
  named = "".join(label.format(run[k]) + ", " for k, label in _TTF_LABELS.items() if run[k] != TTF_DEFAULTS[k])
  decay = "" if run["lr_decay"] == TTF_DEFAULTS["lr_decay"] else f"·{run['lr_decay']:g}^(t−1)"
  return f"{named}{run['pairs']} pairs, lr {run['lr']:g}{decay}, σ {run['sigma']:g}"


def leaves_fall(curve: list, fall: float) -> int | None:
  """The first generation from which behaviour 2's mean training return stays above `fall` (the study's mark
  of the fall), None if its last generation is at or below it; raises if the curve holds no returns."""
  b2 = [p[3][1] for p in curve]
  for g in range(len(b2), 0, -1):
    if b2[g - 1] <= fall:
      return g + 1 if g < len(b2) else None
  return 1


def _fitness_cell(fitness: float | None) -> str:
  """A table cell for a best post-evaluation fitness: "–" where there is none (the curve had ended, or no
  post-evaluation had run yet)."""
  return "–" if fitness is None else f"{fitness:.0f}"


def ttf_table(curves_json: list[str], at: list[int], fall: float) -> str:
  """Saved ttf curves as a markdown table, one block of rows per setting (env, device, strategy, network,
  pairs, lr, σ) and one column per seed: the best post-evaluation fitness at each generation of `at` and at
  the end (with the generation it ended at; the compiling generation is generation 1), the generation
  behaviour 2 leaves the fall (see leaves_fall; "–" for curves saved without returns), and each row's mean
  (population sd, as the study's). Below it, Mann–Whitney U between every two settings with at least two
  seeds each, at each generation of `at` and at the end. BENCHMARKS.md's ttf tables are its output."""
  from warpevo.stats import Summary, compare

  runs: dict[str, dict[int, dict]] = {}
  for path in curves_json:
    try:
      with open(path) as f:
        data = json.load(f)
      saved = [(run.get("seed", TTF_DEFAULTS["seed"]), f"{data['env']}, {data['device']}: {_ttf_setting(run)}", run) for run in data["runs"].values()]
    except OSError as e:
      raise ValueError(f"--table {path}: {e.strerror}") from e
    except (ValueError, KeyError, TypeError, AttributeError) as e:
      raise ValueError(f"--table {path}: not a ttf curves file (as --curves writes them): {e!r}") from e
    for seed, setting, run in saved:
      if seed in runs.setdefault(setting, {}):
        raise ValueError(f"--table {path}: {setting}, seed {seed} is in more than one curve; give each seed once")
      runs[setting][seed] = run
  seeds = sorted({s for by_seed in runs.values() for s in by_seed})
  lines = ["| setting | " + " | ".join(f"seed {s}" for s in seeds) + " | mean (sd) |", "|---" * (len(seeds) + 2) + "|"]
  values: dict[tuple[str, str], list[float]] = {}  # (setting, when) → the seeds' fitness then

  def row(label: str, cells: dict[int, str], v: list[float] | None = None) -> None:
    summary = Summary.of(v) if v else None
    mean = f"{summary.mean:.0f} ({summary.sd:.0f})" if summary else ""
    lines.append(f"| {label} | " + " | ".join(cells.get(s, "") for s in seeds) + f" | {mean} |")

  whens = [f"generation {g}" for g in at] + ["the end"]
  for setting, by_seed in runs.items():
    best = {s: [p[2] for p in r["curve"]] for s, r in by_seed.items()}  # None before the first post-evaluation
    for g, when in zip(at, whens, strict=False):
      then = {s: b[g - 1] for s, b in best.items() if len(b) >= g}
      values[setting, when] = [v for v in then.values() if v is not None]
      row(f"{setting}: best post-evaluation at {when}", {s: _fitness_cell(then.get(s)) for s in best}, values[setting, when])
    values[setting, "the end"] = [b[-1] for b in best.values() if b[-1] is not None]
    row(f"{setting}: at the end (generation)", {s: f"{_fitness_cell(b[-1])} ({len(b)})" for s, b in best.items()}, values[setting, "the end"])
    left = {s: leaves_fall(r["curve"], fall) if len(r["curve"][0]) > 3 else "–" for s, r in by_seed.items()}
    row(f"{setting}: behaviour 2 leaves the fall ({fall:g}) at generation", {s: "never" if g is None else str(g) for s, g in left.items()})
  lines.append("")
  for a, b in itertools.combinations(runs, 2):
    for when in whens:
      if min(len(values[a, when]), len(values[b, when])) >= 2:
        c = compare(values[a, when], values[b, when])
        n = f"{len(values[a, when])} and {len(values[b, when])} seeds"
        lines.append(f"- {a} against {b}, at {when} ({n}): U {c.u:g}, p {c.p:.2g}, effect {c.effect:+.2f}")
  return "\n".join(lines)


_OPTION_OF = {
  "replications": "--replications",
  "es.pairs": "--pairs",
  "rollout.check_every": "--check-every",
  "rollout.streams": "--streams",
  "es.lr": "--lr",
  "es.lr_decay": "--lr-decay",
  "es.sigma": "--sigma",
}
"""The config key each option of the study and ttf cases sets (what validate's errors name)."""


def option_error(a: argparse.Namespace) -> str | None:
  """The first bad value among the parsed options as a one-line error, before any case runs (so none loses
  what an earlier one measured): counts below 1, a negative --seconds, a seed that --seed and --batch would
  train twice (its curve overwritten), or a setting the study and ttf cases would train that
  warpevo.config.validate refuses (its ranges, the training CLI's)."""
  counts = {
    "--nworld": a.nworld,
    "--generations": [a.generations],
    "--iterations": a.iterations,
    "--ls-iterations": a.ls_iterations or [],
    "--episodes": [a.episodes],
    "--batch": [a.batch],
  }
  counts |= {"--at": a.at, "--steps": [a.steps], "--repeats": [a.repeats]}
  for option, values in counts.items():
    for v in values:
      if v < 1:
        return f"{option} {v}: must be ≥ 1"
  if a.seconds < 0:
    return f"--seconds {a.seconds:g}: must be ≥ 0"
  trained = [s + i for s in a.seed for i in range(a.batch)]
  twice = sorted({s for s in trained if trained.count(s) > 1})
  if twice:
    return f"--seed {' '.join(map(str, a.seed))} with --batch {a.batch} trains seed {twice[0]} twice; give seeds at least --batch apart"
  for R, pairs, k, streams, lr, lr_decay, sigma in itertools.product(a.replications, a.pairs, a.check_every, a.streams, a.lr, a.lr_decay, a.sigma):
    cfg = study_config(a.env[0], R, pairs, "cpu", lr=lr, lr_decay=lr_decay, sigma=sigma)
    cfg.rollout.check_every, cfg.rollout.streams = k, streams
    try:
      validate(cfg)
    except ValueError as e:
      return f"{e} (bench.py's {_OPTION_OF[str(e).split('=')[0]]})"
  return None


def _parser() -> argparse.ArgumentParser:
  p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
  p.add_argument("--case", choices=("throughput", "study", "steady", "streams", "solver", "ttf"), nargs="+", default=["throughput"])
  p.add_argument("--env", nargs="+", default=["hopper", "ant"], choices=("hopper", "ant"))
  p.add_argument("--nworld", nargs="+", type=int, default=[1024, 8192, 32768, 65536])
  p.add_argument("--replications", nargs="+", type=int, default=[1, 11, 22, 64])
  p.add_argument("--generations", type=int, default=5)
  p.add_argument("--pairs", nargs="+", type=int, default=[20], help="antithetic pairs per replication (study, ttf)")
  p.add_argument("--check-every", nargs="+", type=int, default=[RolloutConfig.check_every], help="rollout.check_every (study case)")
  p.add_argument("--streams", nargs="+", type=int, default=[RolloutConfig.streams], help="rollout.streams (study case); K (streams case)")
  p.add_argument("--run", help="run dir whose trained policies the solver case evaluates, or whose checkpoints the steady case resumes")
  p.add_argument("--iterations", nargs="+", type=int, default=[10, 4, 3, 2], help="physics.iterations caps (solver case; the first is the baseline)")
  p.add_argument("--ls-iterations", nargs="+", type=int, help="physics.ls_iterations caps (solver case; default: the run's own)")
  p.add_argument("--episodes", type=int, default=20, help="episodes per behaviour per policy (solver case)")
  p.add_argument("--overlap", nargs="+", choices=("auto", "on", "off"), default=["auto"], help="rollout.overlap (study case; auto: on for CUDA)")
  p.add_argument("--lr", nargs="+", type=float, default=[0.01], help="Adam stepsizes (ttf case)")
  p.add_argument("--lr-decay", nargs="+", type=float, default=[TTF_DEFAULTS["lr_decay"]], help="es.lr_decay: the stepsize's factor per generation (ttf case)")
  p.add_argument(
    "--rank-within",
    nargs="+",
    choices=RANK_WITHIN,
    default=[TTF_DEFAULTS["rank_within"]],
    help="centered ranks over every candidate or within each behaviour (ttf case)",
  )
  p.add_argument("--sigma", nargs="+", type=float, default=[TTF_DEFAULTS["sigma"]], help="perturbation std (ttf case)")
  p.add_argument("--seed", nargs="+", type=int, default=[TTF_DEFAULTS["seed"]], help="replication seeds (ttf case)")
  p.add_argument("--batch", type=int, default=TTF_DEFAULTS["batch"], help="replications side by side from each --seed (seeds seed, seed+1, …; ttf case)")
  p.add_argument(
    "--es",
    nargs="+",
    choices=list(ALGORITHMS),
    default=[TTF_DEFAULTS["es"]],
    help="ES algorithms (ttf case); each keeps what its conf/es file sets (SNES its lr)",
  )
  p.add_argument("--together", action="store_true", help="train every ttf setting side by side in one batch (ttf case; default: one run each)")
  p.add_argument("--strategy", nargs="+", choices=list(STRATEGIES), default=[TTF_DEFAULTS["strategy"]], help="evaluation strategies (ttf case)")
  p.add_argument("--network", nargs="+", choices=NETWORK_TYPES, default=[TTF_DEFAULTS["network"]], help="network types (ttf case)")
  p.add_argument("--seconds", type=float, default=60.0, help="wall time per run (ttf case)")
  p.add_argument(
    "--levels",
    nargs="+",
    type=float,
    default=[889.8, 1137.19, 1382.38],
    help="fitness levels (ttf): warpevo's 20 replications of the study's strategy 2 at 50M steps (mean, docs/study.md) and the paper's means for strategies 1 and 2",
  )
  p.add_argument("--curves", help="write the ttf curves to this JSON file")
  p.add_argument("--plot", nargs=2, metavar=("CURVES_JSON", "PNG"), help="plot saved ttf curves and exit")
  p.add_argument("--table", nargs="+", metavar="CURVES_JSON", help="tabulate saved ttf curves per setting and seed and exit")
  p.add_argument("--at", nargs="+", type=int, default=[60], help="generations --table compares at")
  p.add_argument("--fall", type=float, default=70.0, help="behaviour 2's training return below which --table counts it fallen")
  p.add_argument("--steps", type=int, default=50, help="control steps per timed graph")
  p.add_argument("--repeats", type=int, default=3)
  p.add_argument("--device", default="auto")
  return p


def main() -> None:
  p = _parser()
  a = p.parse_args()
  error = option_error(a)
  if error:
    p.error(error)
  if a.plot:
    plot_curves(*a.plot)
    return
  if a.table:
    try:
      print(ttf_table(a.table, a.at, a.fall))
    except ValueError as e:
      p.error(str(e))
    return
  _run_cases(a, p)


def _run_cases(a: argparse.Namespace, p: argparse.ArgumentParser) -> None:
  """Each case --case names, over the products of its options, in the order the cases are listed here."""
  device = resolve(a.device)
  print(f"# device {device} {wp.get_device(device).name}", flush=True)
  if "throughput" in a.case:
    for env in a.env:
      for n in a.nworld:
        throughput(env, n, device, a.steps, a.repeats)
  if "study" in a.case:
    for R in a.replications:
      for pairs in a.pairs:
        for k in a.check_every:
          for streams in a.streams:
            for overlap in a.overlap:
              study(R, device, a.generations, a.env[0], pairs, a.steps, a.repeats, k, streams, {"auto": None, "on": True, "off": False}[overlap])
  if "steady" in a.case:
    if a.run is None:
      p.error("--case steady needs --run RUN_DIR (a run with checkpoints)")
    for R in a.replications:
      steady(a.run, R, device, a.generations)
  if "streams" in a.case:
    for env in a.env:
      for n in a.nworld:
        for k in a.streams:
          streams_overlap(env, n, k, device)
  if "solver" in a.case:
    if a.run is None:
      p.error("--case solver needs --run RUN_DIR (a run with post-evaluated policies)")
    solver(a.run, a.iterations, a.episodes, device, ls_iterations=a.ls_iterations)
  if "ttf" in a.case:
    curves: dict = {}
    keys = ("es", "strategy", "network", "rank_within", "pairs", "lr", "lr_decay", "sigma", "seed", "batch")
    settings = ttf_settings(itertools.product(a.es, a.strategy, a.network, a.rank_within, a.pairs, a.lr, a.lr_decay, a.sigma, a.seed, [a.batch]), keys)
    for group in [settings] if a.together else [[s] for s in settings]:
      time_to_fitness(a.env[0], group, a.seconds, device, a.levels, curves)
      if a.curves:  # rewritten after every run: a call cut off by its time limit keeps the runs it finished
        with open(a.curves, "w") as f:
          json.dump({"env": a.env[0], "device": wp.get_device(device).name, "levels": a.levels, "runs": curves}, f)


if __name__ == "__main__":
  main()
