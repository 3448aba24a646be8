"""Soak (marked slow, not in the default suite; run with ``python -m pytest -m slow``): 200 generations on
the CPU, memory sampled every 50, and the same run resumed every 50 generations ending bit-identical.
Numbers: docs/reliability.md."""

import resource
import time

import numpy as np
import pytest

from warpevo import resume
from warpevo.config import Config, EnvConfig, StrategyConfig
from warpevo.log.arrays import decode
from warpevo.log.reader import read
from warpevo.train import run
from warpevo.trainer import Trainer

pytestmark = pytest.mark.slow
GENERATIONS = 200


def cfg(max_generations: int) -> Config:
  c = Config(
    env=EnvConfig(name="hopper", max_steps=10),
    strategy=StrategyConfig(name="paired"),
    device="cpu",
    max_generations=max_generations,
    quiet=True,
    checkpoint_every=25,
  )
  c.es.pairs = 2
  return c


def rss_mb() -> float:
  with open("/proc/self/status") as f:
    return next(int(ln.split()[1]) for ln in f if ln.startswith("VmRSS")) / 1024


def test_memory_is_flat_over_200_generations():
  t = Trainer(cfg(GENERATIONS), "cpu")
  samples, started = {}, time.perf_counter()
  while t.running:
    for rep, _ in t.step():
      if rep.generation % 50 == 0:
        samples[rep.generation] = rss_mb()
  print(
    f"soak: {GENERATIONS} generations in {time.perf_counter() - started:.1f} s; RSS MB by generation {samples}; peak {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MB"
  )
  assert samples[200] - samples[50] < 20.0


def test_resumed_every_50_generations_is_identical(tmp_path):
  run(cfg(GENERATIONS), str(tmp_path / "straight"))
  d = str(tmp_path / "segments")
  run(cfg(50), d)
  for upto in (100, 150, 200):
    records = resume.load(d)
    run(resume.resolve(records, [f"max_generations={upto}"], False), d, records)
  a, b = read(str(tmp_path / "straight" / "seed_1.mcap")), read(d + "/seed_1.mcap")
  assert [g["generation"] for g in b.generations] == list(range(1, GENERATIONS + 1))
  strip = lambda g: {k: v for k, v in g.items() if k != "wall"}  # noqa: E731
  assert [strip(g) for g in a.generations] == [strip(g) for g in b.generations]
  np.testing.assert_array_equal(decode(a.summary["best_post_theta"]), decode(b.summary["best_post_theta"]))
