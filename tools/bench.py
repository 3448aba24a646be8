"""Benchmarks: raw MJWarp stepping vs warpevo's full rollout, and the study's generation time.

Prints ``case.metric value`` lines. Cases:
- ``throughput``: per env and nworld, control steps (policy + obs + reward + termination + substeps ×
  physics) per second against raw MJWarp (substeps × mjw.step on the same data, continuing from the states
  the rollout reached with its last controls held), both captured as CUDA graphs of the same length.
  Termination is disabled for this case (every world stays live), so the ratio compares equal physics work.
- ``study``: wall time per generation at the study's population for R replications side by side.
Compile time is reported apart (``*.compile_s``).

  python tools/bench.py --case throughput --env hopper ant --nworld 1024 8192
  python tools/bench.py --case study --replications 1 11 22 64 --generations 5
"""

from __future__ import annotations

import argparse
import dataclasses
import time

import mujoco_warp as mjw
import numpy as np
import warp as wp

from warpevo import physics
from warpevo.config import Config, EnvConfig, NetworkConfig, PhysicsConfig, RolloutConfig, StrategyConfig
from warpevo.device import resolve
from warpevo.envs import get_env
from warpevo.network import NetworkSpec
from warpevo.rollout import EnvLayout, Rollout
from warpevo.trainer import Trainer


def emit(case: str, metric: str, value: float) -> None:
  print(f"{case}.{metric} {value:.6g}", flush=True)


def _timed_graph(fn, device: str, steps: int, repeats: int) -> float:
  """Seconds per call of fn, captured as one graph of `steps` calls (eager on the CPU)."""
  dev = wp.get_device(device)
  with wp.ScopedDevice(device):
    if dev.is_cuda:
      with wp.ScopedCapture() as cap:
        for _ in range(steps):
          fn()
      run = lambda: wp.capture_launch(cap.graph)  # noqa: E731
    else:

      def run():
        for _ in range(steps):
          fn()

    run()
    wp.synchronize_device(device)
    best = np.inf
    for _ in range(repeats):
      t0 = time.perf_counter()
      run()
      wp.synchronize_device(device)
      best = min(best, time.perf_counter() - t0)
  return best / steps


def throughput(env_name: str, nworld: int, device: str, steps: int, repeats: int) -> None:
  case = f"throughput.{env_name}.n{nworld}"
  env = dataclasses.replace(get_env(env_name), z_fall=-1e9, pitch_limit=1e9)
  pcfg = PhysicsConfig()
  ecfg = EnvConfig(name=env_name, max_steps=10**9)
  mjm = physics.load_model(env, pcfg)
  L = EnvLayout.read(env, mjm, pcfg.substeps)
  net = NetworkSpec.build(NetworkConfig(hidden=env.hidden), L.nobs, L.nact)
  t0 = time.perf_counter()
  r = Rollout(env, ecfg, pcfg, net, nworld, device, RolloutConfig(check_every=steps))
  rng = np.random.default_rng(0)
  theta = net.init(rng)
  params = theta + 0.02 * rng.standard_normal((nworld, net.nparam))
  seeds = np.arange(nworld)
  r.reset(params, seeds % 2, seeds, seeds, action_noise=0.01)
  with wp.ScopedDevice(device):
    r.control_step()
    wp.synchronize_device(device)
  emit(case, "compile_s", time.perf_counter() - t0)
  sec_rollout = _timed_graph(r.control_step, device, steps, repeats)

  # Raw MJWarp on the same model and data, continuing from the states the rollout reached, the policy's
  # last controls held: the same physics work without warpevo's kernels.
  def raw():
    for _ in range(pcfg.substeps):
      mjw.step(r.m, r.d)

  sec_raw = _timed_graph(raw, device, steps, repeats)
  emit(case, "raw_control_steps_per_s", nworld / sec_raw)
  emit(case, "raw_physics_steps_per_s", nworld * pcfg.substeps / sec_raw)
  emit(case, "rollout_control_steps_per_s", nworld / sec_rollout)
  emit(case, "us_per_world_step", 1e6 * sec_rollout / nworld)
  emit(case, "ratio", sec_raw / sec_rollout)
  overflow = int(np.count_nonzero(r.d.overflow.numpy() & 0x1F))
  emit(case, "overflow_worlds", overflow)


def study(replications: int, device: str, generations: int, env_name: str, pairs: int) -> None:
  case = f"study.{env_name}.R{replications}" + ("" if pairs == 20 else f".pairs{pairs}")
  cfg = Config(env=EnvConfig(name=env_name), strategy=StrategyConfig(name="paired"), replications=replications, max_generations=generations + 1, device=device)
  cfg.network.hidden = get_env(env_name).hidden
  cfg.es.pairs = pairs
  t0 = time.perf_counter()
  tr = Trainer(cfg, device)
  tr.step()  # compiles and captures
  emit(case, "compile_s", time.perf_counter() - t0)
  t0 = time.perf_counter()
  steps0 = sum(r.steps for r in tr.reps)
  for _ in range(generations):
    tr.step()
  wall = (time.perf_counter() - t0) / generations
  steps = (sum(r.steps for r in tr.reps) - steps0) / generations / replications
  emit(case, "worlds", tr.rollout.nworld)
  emit(case, "s_per_generation", wall)
  emit(case, "steps_per_generation_per_replication", steps)
  emit(case, "steps_per_s", steps * replications / wall)
  emit(case, "projected_s_to_50M", 50e6 / steps * wall)


def main() -> None:
  p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
  p.add_argument("--case", choices=("throughput", "study"), nargs="+", default=["throughput"])
  p.add_argument("--env", nargs="+", default=["hopper", "ant"], choices=("hopper", "ant"))
  p.add_argument("--nworld", nargs="+", type=int, default=[1024, 8192, 32768, 65536])
  p.add_argument("--replications", nargs="+", type=int, default=[1, 11, 22, 64])
  p.add_argument("--generations", type=int, default=5)
  p.add_argument("--pairs", type=int, default=20, help="antithetic pairs per replication (study case)")
  p.add_argument("--steps", type=int, default=50, help="control steps per timed graph")
  p.add_argument("--repeats", type=int, default=3)
  p.add_argument("--device", default="auto")
  a = p.parse_args()
  device = resolve(a.device)
  print(f"# device {device} {wp.get_device(device).name}", flush=True)
  if "throughput" in a.case:
    for env in a.env:
      for n in a.nworld:
        throughput(env, n, device, a.steps, a.repeats)
  if "study" in a.case:
    for R in a.replications:
      study(R, device, a.generations, a.env[0], a.pairs)


if __name__ == "__main__":
  main()
