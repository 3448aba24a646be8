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
import itertools
import json
import sys
from pathlib import Path

import warp as wp

from warpevo.config import NETWORK_TYPES, RANK_WITHIN, RolloutConfig, validate
from warpevo.device import resolve
from warpevo.es import ALGORITHMS
from warpevo.strategies import STRATEGIES

if __package__ in (None, ""):  # run as a script (python tools/bench.py): its cases are the package tools.benchmarks
  sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tools.benchmarks.curves import plot_curves, ttf_table  # noqa: E402
from tools.benchmarks.protocol import steady, study, study_config  # noqa: E402
from tools.benchmarks.solver import solver  # noqa: E402
from tools.benchmarks.throughput import streams_overlap, throughput  # noqa: E402
from tools.benchmarks.ttf import TTF_DEFAULTS, time_to_fitness, ttf_settings  # noqa: E402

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
