"""Soak (marked slow, not in the default suite; run with ``python -m pytest -m slow``): 200 generations on
the CPU, memory sampled every 50; the same run resumed every 50 generations ending bit-identical; a run
SIGKILLed at 10 random moments and started again each time ending bit-identical. Numbers: docs/reliability.md."""

import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from warpevo import resume
from warpevo.config import Config, EnvConfig, StrategyConfig
from warpevo.job import run
from warpevo.log.arrays import decode
from warpevo.log.reader import read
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
      if rep.state.generation % 50 == 0:
        samples[rep.state.generation] = rss_mb()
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


KILL_ARGS = ["replications=2", "max_generations=1500", "es.pairs=2", "env.max_steps=25", "checkpoint_every=4", "device=cpu", "quiet=true", "auto_resume=true"]
KILLS = 10


def _generations(run_dir: Path) -> list[list[dict]]:
  return [[{k: v for k, v in g.items() if k != "wall"} for g in read(str(run_dir / f"seed_{s}.mcap")).generations] for s in (1, 2)]


def test_sigkilled_at_ten_random_points_and_requeued_ends_identical(tmp_path):
  """A 2-replication run SIGKILLed at 10 random moments (start-up, training, a checkpoint, a resume's log
  rewrite, the ending) and started again each time with the same command and auto_resume=true, as a
  requeued job is: it ends with every generation logged once, bit-identical to the run uninterrupted."""
  cmd = [sys.executable, "-m", "warpevo", *KILL_ARGS]
  straight = tmp_path / "straight"
  assert subprocess.run([*cmd, f"hydra.run.dir={straight}"], capture_output=True, timeout=600).returncode == 0
  d, rng, killed, started = tmp_path / "killed", np.random.default_rng(), [], time.perf_counter()
  for _ in range(KILLS):
    proc = subprocess.Popen([*cmd, f"hydra.run.dir={d}"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    after = float(rng.uniform(3.0, 12.0))  # start-up (~5 s on the CPU) included: some kills come before training
    try:
      proc.wait(timeout=after)  # it ended before its kill: the next start finds it finished, or goes on
    except subprocess.TimeoutExpired:
      proc.kill()
      proc.wait()
    logs = [read(str(p)) for p in sorted(d.glob("seed_*.mcap"))]
    killed.append((round(after, 1), [len(r.generations) for r in logs], [len(r.checkpoints) for r in logs], (d / "summary.json").exists()))
  assert sum(not done for *_, done in killed) >= 8, killed  # the kills hit a run in progress
  p = subprocess.run([*cmd, f"hydra.run.dir={d}"], capture_output=True, text=True, timeout=600)
  assert p.returncode == 0, p.stderr
  print(f"soak: killed after (s, generations logged, checkpoints, finished) {killed}; {time.perf_counter() - started:.0f} s in all")
  assert (d / "summary.json").exists() and not list(d.glob("*.resume"))
  assert [[g["generation"] for g in gens] for gens in _generations(d)] == [list(range(1, 1501))] * 2
  assert _generations(d) == _generations(straight)
  for s in (1, 2):
    a, b = (read(str(x / f"seed_{s}.mcap")).summary for x in (straight, d))
    np.testing.assert_array_equal(decode(a["best_post_theta"]), decode(b["best_post_theta"]))
