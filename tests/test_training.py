"""The training loop: strategies, batched replications equal solo runs, budgets, and learning."""

import dataclasses

import numpy as np
import pytest
from conftest import one_done_at_resume

from warpevo.config import Config, EnvConfig, StrategyConfig
from warpevo.es import openai, shaping
from warpevo.strategies import STRATEGIES, get_strategy
from warpevo.strategies.base import Strategy
from warpevo.trainer import Runner, Trainer


def small(strategy="paired", **kw) -> Config:
  cfg = Config(env=EnvConfig(name="hopper", max_steps=30), strategy=StrategyConfig(name=strategy), device="cpu", max_generations=3, **kw)
  cfg.es.pairs = 3
  return cfg


def history(trainer, per_step=None):
  """Every completed generation as (seed, generation, best, centroid, post, steps); per_step, if given,
  collects the seeds each step completed."""
  out = []
  while trainer.running:
    done = trainer.step()
    if per_step is not None:
      per_step.append(sorted(rep.seed for rep, _ in done))
    out += [(rep.seed, s["generation"], s["fitness_best"], s["fitness_centroid"], s["post_fitness"], s["steps"]) for rep, s in done]
  return out


def test_strategy_assignments():
  rng = np.random.default_rng(0)
  pb = get_strategy("per_behaviour", 4).assign(rng, 3)
  np.testing.assert_array_equal(pb, np.tile([0, 1], (7, 1)))
  pr = get_strategy("paired", 4).assign(rng, 50)[:, 0]
  assert pr.shape == (101,)
  np.testing.assert_array_equal(pr[0:100:2], pr[1:100:2])  # both members of a pair: same behaviour
  assert 0.3 < pr.mean() < 0.7
  np.testing.assert_array_equal(get_strategy("paired", 4).post_behaviours(), [0, 1, 0, 1])
  with pytest.raises(ValueError, match="valid choices: per_behaviour, paired"):
    get_strategy("pairs", 4)


def test_es_name_picks_the_algorithm_the_trainer_runs(monkeypatch):
  """es.name selects the module whose ask and tell every generation calls (ALGORITHMS, the one list that
  validation also reads): a registered copy of OpenAI-ES is asked and told once a generation and trains the
  run openai trains."""
  import types

  from warpevo import es

  calls = []
  probe = types.ModuleType("probe")
  probe.ESState = openai.ESState
  probe.ask = lambda *a: calls.append("ask") or openai.ask(*a)
  probe.tell = lambda *a: calls.append("tell") or openai.tell(*a)
  monkeypatch.setitem(es.ALGORITHMS, "probe", probe)
  cfg = small()  # 3 generations
  want = history(Trainer(cfg, "cpu"))
  cfg.es.name = "probe"
  assert history(Trainer(cfg, "cpu")) == want
  assert calls.count("ask") == 3 and calls.count("tell") == 3


@pytest.mark.parametrize("strategy", ["paired", "per_behaviour"])
def test_rank_within_behaviour_reaches_the_update(strategy, monkeypatch):
  """es.rank_within=behaviour: the update gets each behaviour's episodes ranked apart (every behaviour's
  utilities span −0.5 … 0.5 for paired), not the ranks of the fitness; same generation-1 returns either way."""
  told, shaped = {}, {}
  tell, utilities = openai.tell, shaping.utilities

  def spy_tell(state, eps, utility, cfg):
    told.setdefault(cfg.rank_within, []).append(utility)
    return tell(state, eps, utility, cfg)

  def spy_utilities(fitness, returns, behaviours, rank_within):
    shaped.setdefault(rank_within, []).append((fitness, behaviours))
    return utilities(fitness, returns, behaviours, rank_within)

  monkeypatch.setattr(openai, "tell", spy_tell)
  monkeypatch.setattr(shaping, "utilities", spy_utilities)
  runs = {}
  for rank_within in ("all", "behaviour"):
    cfg = small(strategy)
    cfg.es.rank_within = rank_within
    runs[rank_within] = history(Trainer(cfg, "cpu"))
  assert runs["all"][0] == runs["behaviour"][0]  # generation 1: the same candidates and episodes
  assert runs["all"][1:] != runs["behaviour"][1:]  # then different updates
  fitness, behaviours = shaped["behaviour"][0]
  np.testing.assert_array_equal(told["all"][0], shaping.centered_ranks(fitness))
  u = told["behaviour"][0]
  assert not np.allclose(u, shaping.centered_ranks(fitness))
  np.testing.assert_allclose(u.sum(), 0.0, atol=1e-12)
  if strategy == "paired":
    for k in np.unique(behaviours):
      rows = behaviours[:, 0] == k
      assert (u[rows].min(), u[rows].max()) == (-0.5, 0.5)


@pytest.mark.parametrize("strategy", ["paired", "per_behaviour"])
def test_batched_replication_equals_solo_run(strategy):
  batched = Trainer(small(strategy, replications=2, seed=1), "cpu")
  hb = history(batched)
  solo = Trainer(small(strategy, replications=1, seed=2), "cpu")
  hs = history(solo)
  assert [h for h in hb if h[0] == 2] == hs
  assert [h for h in hb if h[0] == 1] != hs
  np.testing.assert_array_equal(batched.reps[1].state.es.theta, solo.reps[0].state.es.theta)
  assert batched.reps[1].summary() | {"wall_time": 0} == solo.reps[0].summary() | {"wall_time": 0}


def test_replications_advance_at_their_own_pace():
  """With episodes longer than check_every, slots finish at different chunks: a replication starts its next
  generation while others are still running — and each still ends exactly as its solo run."""
  cfg = small(replications=3, seed=5)
  cfg.env.max_steps, cfg.rollout.check_every = 80, 10
  t = Trainer(cfg, "cpu")
  per_step: list = []
  hb = history(t, per_step)
  assert any(0 < len(d) < 3 for d in per_step), per_step  # not in lockstep
  for k, seed in enumerate((5, 6, 7)):
    solo_cfg = small(replications=1, seed=seed)
    solo_cfg.env.max_steps, solo_cfg.rollout.check_every = 80, 10
    solo = Trainer(solo_cfg, "cpu")
    hs = history(solo)
    assert [h for h in hb if h[0] == seed] == hs
    np.testing.assert_array_equal(t.reps[k].state.es.theta, solo.reps[0].state.es.theta)


def test_a_replication_done_at_resume_gets_a_narrow_slot_and_the_others_end_as_they_would():
  """Resumed with one replication already at its limit (nothing pending), the batch is built after the
  restore and gives that one BEHAVIOURS worlds instead of a generation's; the others end exactly as
  uninterrupted, and its best policy's episodes still come out."""
  t, ref = one_done_at_resume(dataclasses.replace(small(replications=3, seed=5), max_generations=4), "cpu")  # seed 6 at generation 4
  assert [r.active for r in t.reps] == [True, False, True]
  full = ref.slots[0].hi - ref.slots[0].lo
  assert t.rollout.nworld == 2 * full + 2 and [s.hi - s.lo for s in t.slots] == [full, 2, full]
  history(t)
  for a, b in zip(t.reps, ref.reps):
    np.testing.assert_array_equal(a.state.es.theta, b.state.es.theta)
    assert a.summary() | {"wall_time": 0} == b.summary() | {"wall_time": 0}
  assert sorted(t.best_episodes()) == [5, 6, 7] and [e["behaviour"] for e in t.best_episodes()[6]] == [0, 1]


def test_overlap_launches_ahead_without_changing_results():
  """rollout.overlap: the next control steps are launched before the finished slots' ES steps, so a refilled
  slot starts one check later — more control steps in all, the same generations for every replication.
  Auto (null) is off on the CPU."""
  cfg = small(replications=3, seed=5)
  cfg.env.max_steps, cfg.rollout.check_every = 80, 10
  assert Trainer(cfg, "cpu").overlap is False
  runs = {}
  for overlap in (False, True):
    t = Trainer(dataclasses.replace(cfg, rollout=dataclasses.replace(cfg.rollout, overlap=overlap)), "cpu")
    assert t.overlap is overlap
    runs[overlap] = (t, history(t))
  (off, h_off), (on, h_on) = runs[False], runs[True]
  for seed in (5, 6, 7):
    assert [h for h in h_on if h[0] == seed] == [h for h in h_off if h[0] == seed]
  assert on.rollout.timing.control_steps > off.rollout.timing.control_steps
  for a, b in zip(off.reps, on.reps):
    np.testing.assert_array_equal(a.state.es.theta, b.state.es.theta)


def test_streams_split_the_replications_without_changing_results():
  """rollout.streams=2: the replications run as two trainers (own rollouts) advanced in turn; every
  replication ends exactly as in one batch, and the trainers' generations interleave."""
  cfg = small(replications=3, seed=5)
  cfg.env.max_steps, cfg.rollout.check_every = 80, 10
  one = Runner(cfg, "cpu")
  cfg2 = dataclasses.replace(cfg, rollout=dataclasses.replace(cfg.rollout, streams=2))
  two = Runner(cfg2, "cpu")
  assert [t.seeds for t in two.trainers] == [[5, 6], [7]]
  assert two.nworld == one.nworld
  h1, h2 = history(one), history(two)
  assert sorted(h1) == sorted(h2)
  order = [h[:2] for h in h2]
  assert order.index((7, 1)) < order.index((5, 2))  # the second trainer runs alongside, not after, the first
  for a, b in zip(one.reps, two.reps):
    np.testing.assert_array_equal(a.state.es.theta, b.state.es.theta)


def test_runs_together_share_a_batch_only_when_their_physics_match():
  """Runner.together: runs that differ in strategy, network type or split share one trainer (one rollout,
  each replication's slot its own width and gated units); a different episode length, hidden layer or
  device, rollout.share=false or streams > 1 gets a batch of its own; a mismatched join is refused."""
  from warpevo.config import NetworkConfig

  base = small(replications=2)

  def variant(strategy="paired", network=None, **kw):
    return dataclasses.replace(base, strategy=StrategyConfig(name=strategy), network=network or NetworkConfig(), **kw)

  gated = NetworkConfig(type="gated")
  runs = [
    (variant(), "cpu"),
    (variant("per_behaviour", gated), "cpu"),
    (variant(network=NetworkConfig(type="gated", split="reference_code")), "cpu"),
    (variant(env=EnvConfig(name="hopper", max_steps=40)), "cpu"),
    (variant(network=NetworkConfig(hidden=20)), "cpu"),
    (variant(rollout=dataclasses.replace(base.rollout, share=False)), "cpu"),
    (variant(rollout=dataclasses.replace(base.rollout, streams=2)), "cpu"),
  ]
  r = Runner.together(runs)
  shared = r[0].trainers[0]
  assert [x.trainers[0] is shared for x in r] == [True, True, True, False, False, False, False]
  assert [x.runs for x in r] == [3, 3, 3, 1, 1, 1, 1] and len(r[6].trainers) == 2
  assert [len(x.reps) for x in r] == [2] * 7 and all(rep in shared.reps for x in r[:3] for rep in x.reps)
  assert shared.rollout.nworld == 80 and shared.rollout.arrays.ngated.numpy().tolist() == [0, 0, 25, 25, 16, 16]
  assert [s.hi - s.lo for s in shared.slots] == [11, 11, 18, 18, 11, 11]  # 7 individuals × 1 or 2 episodes + 4
  with pytest.raises(ValueError, match="must match its physics"):
    Trainer(base, "cpu", joined=[(runs[3][0], None)])


def test_budget_stops_at_generation_boundary_and_counts_post_steps():
  cfg = small(budget_steps=300)
  cfg.max_generations = None
  t = Trainer(cfg, "cpu")
  h = history(t)
  rep = t.reps[0]
  steps = [s for *_, s in h]
  assert steps[-1] >= 300 > steps[-2]  # stopped at the first boundary past the budget
  assert rep.state.steps > steps[-1]  # the last post-evaluation ran after it, and counted
  assert rep.state.pending is None and rep.state.post_evaluations == rep.state.generation  # every generation's, the last too


@dataclasses.dataclass(frozen=True)
class Forward(Strategy):
  """Behaviour 1 only: a learning probe (a third strategy is one small class)."""

  def assign(self, rng, pairs):
    return np.zeros((2 * pairs + 1, 1), int)

  def post_behaviours(self):
    return np.zeros(self.post_episodes, int)


@pytest.mark.parametrize("sign", [1, -1], ids=["es", "es-sign-flipped"])
def test_hopper_learns_to_move_forward(sign, monkeypatch):
  """Mean training fitness (behaviour 1, jump forward) rises clearly in 15 generations; with the gradient's
  sign flipped the same check must fail — the test can tell a broken update."""
  monkeypatch.setitem(STRATEGIES, "forward", Forward)
  if sign < 0:
    g = openai.gradient
    monkeypatch.setattr(openai, "gradient", lambda eps, f: -g(eps, f))
  cfg = Config(env=EnvConfig(name="hopper", max_steps=60), strategy=StrategyConfig(name="forward", post_episodes=2), device="cpu", max_generations=15)
  cfg.es.pairs = 10
  cfg.es.normalizer_all = True
  t = Trainer(cfg, "cpu")
  means = []
  while t.running:
    means += [s["fitness_mean"] for _, s in t.step()]
  improved = np.mean(means[-3:]) - np.mean(means[:3]) > 10.0
  assert improved == (sign > 0), means


def test_nonfinite_candidates_rank_last_and_are_counted(monkeypatch):
  """NaN parameters in one candidate per generation: the run completes, each generation counts exactly that
  episode as failed (non-finite), the candidate ranks last, and the progress line shows it."""
  from warpevo import progress

  ask = openai.ask

  def poisoned(state, rng, cfg):
    eps, cand = ask(state, rng, cfg)
    cand[3] = np.nan
    return eps, cand

  monkeypatch.setattr(openai, "ask", poisoned)
  cfg = small()
  cfg.quiet = False
  seen = []
  t = Trainer(cfg, "cpu")
  while t.running:
    seen += [s for _, s in t.step()]
  assert [s["failed"] for s in seen] == [1, 1, 1] and [s["reasons"]["nonfinite"] for s in seen] == [1, 1, 1]
  assert all(np.isfinite(s["fitness_best"]) for s in seen) and np.isfinite(t.reps[0].state.best_post.fitness)
  assert "failed episodes 1 (nonfinite 1, overflow 0)" in progress.line(
    [(t.reps[0], seen[-1])], cfg.budget_steps, cfg.max_generations, 0.0, seen[-1]["generation"]
  )


def test_generations_in_which_every_candidate_failed_take_no_step_and_stop_the_run(monkeypatch, tmp_path):
  """From the third generation every candidate's parameters are NaN: those generations take no ES step
  (Adam's step count stays 2, the log says es_step false and counts them), and the third in a row
  (max_failed_generations=3) stops the run with one line and a checkpoint to resume from."""
  from warpevo import job
  from warpevo.log.reader import read

  ask = openai.ask

  def poisoned(state, rng, cfg):
    eps, cand = ask(state, rng, cfg)
    if state.t >= 2:
      cand[:] = np.nan
    return eps, cand

  monkeypatch.setattr(openai, "ask", poisoned)
  cfg = small(max_failed_generations=3)
  cfg.max_generations, cfg.quiet = 10, True
  with pytest.raises(job.TrainingFailed, match=r"^seed 1: no candidate's episodes ran without failing .* in 3 generations in a row; checkpointed"):
    job.run(cfg, str(tmp_path))
  rec = read(str(tmp_path / "seed_1.mcap"))
  assert [g["es_step"] for g in rec.generations] == [True, True, False, False, False]
  assert [g["failed_in_a_row"] for g in rec.generations] == [0, 0, 1, 2, 3]
  assert (rec.checkpoints[-1]["generation"], rec.checkpoints[-1]["es"]["t"], rec.checkpoints[-1]["failed_in_a_row"]) == (5, 2, 3)
  assert not (tmp_path / "summary.json").exists()


def test_contact_overflow_fails_episodes_without_stopping_the_run(monkeypatch):
  """A forced overflow (one contact slot per world): the episodes still running when the shared contact
  pool overflows end as `overflow` and rank last, the generation counts them as failed, and the run
  completes. MJWarp's contact pool is shared by all worlds (naconmax), so an overflow marks every world
  still running in the batch."""
  from warpevo import physics

  capacity = physics.contact_capacity
  monkeypatch.setattr(physics, "contact_capacity", lambda m: (1, capacity(m)[1]))
  t = Trainer(small(), "cpu")
  seen = []
  while t.running:
    seen += [s for _, s in t.step()]
  for s in seen:  # an episode can still end otherwise (a fall) before the shared pool overflows
    assert s["reasons"]["overflow"] >= t.reps[0].ntrain // 2 and s["failed"] == s["reasons"]["overflow"] + s["reasons"]["nonfinite"]
  assert t.reps[0].state.generation == 3 and t.reps[0].state.post_evaluations == 3


def test_line_search_limit_is_counted_not_printed(capfd):
  """A line search of one iteration rarely converges: MJWarp flags those worlds, each generation counts the
  episodes that hit the limit (and the progress line shows them), and nothing is printed per step (MJWarp
  would print a warning from inside its kernels unless told not to)."""
  import ctypes

  from warpevo import progress

  cfg = small()
  cfg.physics.ls_iterations = 1
  t = Trainer(cfg, "cpu")
  seen = []
  while t.running:
    seen += [s for _, s in t.step()]
  ctypes.CDLL(None).fflush(None)  # the kernels' printf goes through C's stdout buffer
  printed = capfd.readouterr()
  assert "linesearch" not in printed.out + printed.err
  assert all(0 < s["ls_limit"] <= t.reps[0].ntrain for s in seen)
  assert f"line-search limit in {seen[-1]['ls_limit']} episodes" in progress.line(
    [(t.reps[0], seen[-1])], cfg.budget_steps, cfg.max_generations, 0.0, seen[-1]["generation"]
  )
