"""OpenAI-ES: fitness shaping with exact numbers, one update against a hand-written transcription of the
study's formulas (to 1e-12), the sign convention, ranks within each behaviour, and the normaliser."""

import numpy as np
import pytest

from warpevo.config import ESConfig
from warpevo.es import openai
from warpevo.es.normalizer import Normalizer
from warpevo.es.shaping import behaviour_ranks, centered_ranks, utilities


def test_centered_ranks_exact():
  np.testing.assert_array_equal(centered_ranks([3.0, 1.0, 2.0]), [0.5, -0.5, 0.0])
  np.testing.assert_array_equal(centered_ranks([10.0, -1.0, 4.0, 7.0, 0.0]), [0.5, -0.5, 0.0, 0.25, -0.25])


def test_centered_ranks_ties_keep_index_order():
  np.testing.assert_array_equal(centered_ranks([1.0, 1.0, 0.0]), [0.0, 0.5, -0.5])


def test_nan_ranks_last():
  np.testing.assert_allclose(centered_ranks([np.nan, 2.0, 1.0, np.nan]), [-0.5, 0.5, 1 / 6, -1 / 6], atol=1e-15)


def test_centered_ranks_of_one_is_zero():
  np.testing.assert_array_equal(centered_ranks([7.0]), [0.0])


def test_behaviour_ranks_rank_each_behaviour_apart():
  """Paired episodes: behaviour 1's returns (10, 30, 20, 40) and behaviour 2's (900, 100, 500, 300) each span
  the utilities −0.5 … 0.5 on their own; ranked together, behaviour 2's spread would take the extremes."""
  returns = np.array([[10.0], [900.0], [30.0], [100.0], [20.0], [500.0], [40.0], [300.0]])
  behaviours = np.array([[0], [1], [0], [1], [0], [1], [0], [1]])
  third = 1 / 3
  np.testing.assert_allclose(behaviour_ranks(returns, behaviours), [-0.5, 0.5, third - 0.5 + third, -0.5, third - 0.5, 0.5 - third, 0.5, third - 0.5])
  np.testing.assert_array_equal(utilities(returns[:, 0], returns, behaviours, "all"), centered_ranks(returns[:, 0]))


def test_behaviour_ranks_average_an_individuals_episodes():
  """Strategy 1 (both behaviours per individual): the mean of its two per-behaviour ranks; a NaN ranks last."""
  returns = np.array([[1.0, 30.0], [2.0, 10.0], [np.nan, 20.0]])
  behaviours = np.tile([0, 1], (3, 1))
  np.testing.assert_allclose(behaviour_ranks(returns, behaviours), [(0.0 + 0.5) / 2, (0.5 - 0.5) / 2, (-0.5 + 0.0) / 2])
  with pytest.raises(ValueError, match="unknown es.rank_within 'pair'; valid choices: all, behaviour"):
    utilities(returns.mean(1), returns, behaviours, "pair")


def reference_update(theta, m, v, t, eps, fitness, lr, b1, b2, e, wd):
  """A line-by-line transcription of evorobotpy's salimans.py update (docs/protocol.md)."""
  B = eps.shape[0]
  index = np.argsort(fitness, kind="stable")
  utilities = np.zeros(2 * B)
  for i in range(2 * B):
    utilities[index[i]] = i
  utilities /= 2 * B - 1
  utilities -= 0.5
  weights = np.zeros(B)
  for i in range(B):
    weights[i] = utilities[2 * i] - utilities[2 * i + 1]
  g = np.zeros(theta.size)
  for i in range(B):
    g += weights[i] * eps[i]
  g /= 2 * B
  globalg = -g + wd * theta
  t += 1
  a = lr * np.sqrt(1.0 - b2**t) / (1.0 - b1**t)
  m = b1 * m + (1.0 - b1) * globalg
  v = b2 * v + (1.0 - b2) * (globalg * globalg)
  return theta - a * m / (np.sqrt(v) + e), m, v, t


@pytest.mark.parametrize("lr_decay", [1.0, 0.9])
def test_update_matches_reference(lr_decay):
  """Three updates; with es.lr_decay the reference's stepsize is lr·lr_decay^(t−1) at its step t."""
  cfg = ESConfig(pairs=5, lr_decay=lr_decay)
  rng = np.random.default_rng(3)
  state = openai.ESState.init(rng.standard_normal(12))
  ref = (state.theta.copy(), state.m.copy(), state.v.copy(), 0)
  for step in range(3):
    eps, cand = openai.ask(state, rng, cfg)
    np.testing.assert_allclose(cand[0::2], state.theta + cfg.sigma * eps)
    np.testing.assert_allclose(cand[1::2], state.theta - cfg.sigma * eps)
    fitness = rng.standard_normal(2 * cfg.pairs)
    state = openai.tell(state, eps, centered_ranks(fitness), cfg)
    ref = reference_update(*ref, eps, fitness, cfg.lr * lr_decay**step, cfg.beta1, cfg.beta2, cfg.epsilon, cfg.weight_decay)
    np.testing.assert_allclose(state.theta, ref[0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(state.m, ref[1], rtol=0, atol=1e-12)
    np.testing.assert_allclose(state.v, ref[2], rtol=0, atol=1e-12)
    assert state.t == ref[3]


def test_update_climbs_a_linear_fitness():
  """Fitness = c·θ is maximised: θ must move along c (a flipped sign moves it against)."""
  cfg = ESConfig(pairs=20, weight_decay=0.0)
  rng = np.random.default_rng(0)
  c = rng.standard_normal(8)
  state = openai.ESState.init(np.zeros(8))
  for _ in range(20):
    eps, cand = openai.ask(state, rng, cfg)
    state = openai.tell(state, eps, centered_ranks(cand @ c), cfg)
  assert state.theta @ c / np.linalg.norm(c) > 0.15
  cos = state.theta @ c / np.linalg.norm(state.theta) / np.linalg.norm(c)
  assert cos > 0.9


def test_failed_candidates_pull_away():
  cfg = ESConfig(pairs=1, weight_decay=0.0)
  state = openai.ESState.init(np.zeros(2))
  eps = np.array([[1.0, 0.0]])
  u = centered_ranks(np.array([np.nan, 0.0]))  # the + candidate failed: ascend towards −ε
  assert openai.gradient(eps, u)[0] < 0
  assert openai.tell(state, eps, u, cfg).theta[0] < 0


def test_normalizer():
  n = Normalizer.init(2)
  np.testing.assert_allclose(n.mean, [0, 0])
  np.testing.assert_allclose(n.std, [1, 1])  # sumsq/count = 1
  x = np.array([[1.0, 10.0], [3.0, 10.0]])
  n.add(x.sum(0), (x**2).sum(0), 2)
  np.testing.assert_allclose(n.mean, x.sum(0) / 2.01)
  var = (x**2).sum(0) / 2.01 + 0.01 / 2.01 - n.mean**2
  np.testing.assert_allclose(n.std, np.sqrt(np.maximum(var, 0.01)))
  c = Normalizer.init(1)
  c.add(np.array([1000.0]), np.array([1000.0]), 1000)  # a constant input of 1: variance ~0, floored
  assert c.std[0] == pytest.approx(0.1)
