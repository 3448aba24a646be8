"""What the cases share: the `case.metric value` line, a graph timed by its replays, the launch counter,
and a rollout whose worlds all stay live."""

from __future__ import annotations

import contextlib
import dataclasses
import time

import numpy as np
import warp as wp

from warpevo import envs
from warpevo.config import EnvConfig, NetworkConfig, PhysicsConfig, RolloutConfig
from warpevo.envs.layout import policy_network
from warpevo.rollout import Rollout


def emit(case: str, metric: str, value: float) -> None:
  print(f"{case}.{metric} {value:.6g}", flush=True)


def timed_graph(fn, device: str, steps: int, repeats: int, before=None) -> float:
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
  return {name: timed_graph(fn, device, steps, repeats) for name, fn in r.step.stages().items()}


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
