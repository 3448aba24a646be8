"""The ``solver`` case: a run's trained policies under several solver and line-search caps."""

from __future__ import annotations

import dataclasses
import functools
import itertools
import time

import numpy as np
from scipy import stats

from warpevo import envs
from warpevo.policies import PolicyEpisodes, best_policies
from warpevo.rollout import Rollout, Timing

from .timing import counted_launches, emit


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
