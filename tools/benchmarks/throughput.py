"""The ``throughput`` case (the rollout against raw MJWarp, stage by stage) and the ``streams`` case (small
batches side by side on CUDA streams)."""

from __future__ import annotations

import time

import numpy as np
import warp as wp

from warpevo.kernels.noop import noop
from warpevo.rollout import Rollout
from warpevo.step import OVERFLOW_MASK

from .timing import counted_launches, emit, live_rollout, stage_costs, timed_graph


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

  sec_rollout = timed_graph(rollout_steps, device, 1, repeats, before=r.start) / steps
  sec_raw = timed_graph(raw_steps, device, 1, repeats, before=r.start) / steps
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

  sec_noop = timed_graph(noop_launches, device, steps, repeats)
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
