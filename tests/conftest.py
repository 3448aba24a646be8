"""Shared fixtures. Tests run on Warp's CPU device (CUDA tests are marked ``gpu`` and skip without one);
kernels compile once per process into a cache under .cache/ (override with WARP_CACHE_PATH)."""

import dataclasses
import os
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
os.environ.setdefault("WARP_CACHE_PATH", str(ROOT / ".cache" / "warp"))
os.environ.setdefault("MUJOCO_GL", "egl")  # headless rendering (replay); read at mujoco's first import

import numpy as np  # noqa: E402
import pytest  # noqa: E402
import warp as wp  # noqa: E402

import warpevo.device  # noqa: E402,F401  (configures Warp's logging)
from warpevo import checkpoint, envs  # noqa: E402
from warpevo.config import EnvConfig, NetworkConfig, PhysicsConfig, RolloutConfig  # noqa: E402
from warpevo.network import NetworkSpec  # noqa: E402
from warpevo.rollout import Rollout  # noqa: E402
from warpevo.trainer import Trainer  # noqa: E402

HAS_CUDA = wp.get_cuda_device_count() > 0


def pytest_collection_modifyitems(config, items):
  skip = pytest.mark.skip(reason="needs a CUDA device")
  for item in items:
    if "gpu" in item.keywords and not HAS_CUDA:
      item.add_marker(skip)


def make_rollout(
  env_name: str, nworld: int, max_steps: int = 50, device: str = "cpu", network: NetworkConfig | None = None, physics: PhysicsConfig | None = None, **env_kw
) -> Rollout:
  env_cfg = EnvConfig(name=env_name, max_steps=max_steps, **env_kw)
  net_cfg = network or NetworkConfig(hidden=envs.builtin_hidden(env_name))
  nin = {"hopper": 17, "ant": 30}[env_name]
  nout = {"hopper": 3, "ant": 8}[env_name]
  net = NetworkSpec.build(net_cfg, nin, nout)
  return Rollout(envs.spec(env_cfg), env_cfg, physics or PhysicsConfig(), net, nworld, device, RolloutConfig(check_every=10))


def bench_metrics(capsys, case: str) -> dict[str, str]:
  """The `case.metric value` lines tools/bench.py printed so far whose name starts with case, by name."""
  return dict(line.rsplit(" ", 1) for line in capsys.readouterr().out.splitlines() if line.startswith(case))


def random_params(net: NetworkSpec, n: int, seed: int = 0, scale: float = 0.02) -> np.ndarray:
  rng = np.random.default_rng(seed)
  theta = net.init(rng)
  return theta + scale * rng.standard_normal((n, net.nparam))


@pytest.fixture(scope="session")
def hopper4():
  return make_rollout("hopper", 4)


@pytest.fixture(scope="session")
def ant4():
  return make_rollout("ant", 4)


def one_done_at_resume(cfg, device: str):
  """A Trainer of cfg (three replications) resumed with its second replication already at cfg's limit and
  the others at generation 2 — restored before the batch is built, as a resumed run is — and the
  uninterrupted run of cfg it was restored from."""
  full = Trainer(cfg, device)
  full.run()
  early = Trainer(dataclasses.replace(cfg, max_generations=2), device)
  early.run()
  t = Trainer(cfg, device)
  for rep, src in zip(t.reps, (early.reps[0], full.reps[1], early.reps[2]), strict=True):
    rep.restore(checkpoint.from_message(checkpoint.to_message(src.state), rep.state))
    rep.state.training = not rep.out_of_budget()
  return t, full
