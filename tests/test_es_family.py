"""The ES family behind ``es=``: PGPE, SNES and separable CMA-ES. Each ``tell`` against its paper's update
written out here element by element (loops, not the modules' vector code), each climbing a quadratic, and
each trained, checkpointed and resumed exactly on the CPU."""

import math

import numpy as np
import pytest
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from warpevo import resume
from warpevo.conf import CONF_DIR
from warpevo.config import ESConfig, register
from warpevo.es import ALGORITHMS, cmaes, pgpe, snes
from warpevo.es.shaping import centered_ranks
from warpevo.job import run
from warpevo.log.reader import read

RNG = np.random.default_rng(7)
N, B = 3, 3  # parameters, pairs
EPS = RNG.standard_normal((B, N))
UTIL = centered_ranks(RNG.standard_normal(2 * B))


def test_pgpe_tell_is_the_papers_update():
  """Sehnke et al. 2010 with symmetric sampling: g_θ,i = Σ_b (u⁺−u⁻)/2·ε_bi / B, g_σ,i = Σ_b ((u⁺+u⁻)/2 − ū)·
  (ε_bi² − σ_i²)/σ_i / B; one Adam step of θ; σ + α_σ·g_σ clipped to ±20%."""
  cfg = ESConfig(name="pgpe", lr=0.05, sigma=0.1, sigma_lr=0.2)
  state = pgpe.ESState.init(np.array([0.5, -1.0, 2.0]), cfg)
  state.sigma = np.array([0.1, 0.2, 0.05])
  eps = EPS * state.sigma
  new = pgpe.tell(state, eps, UTIL, cfg)
  ubar = sum(UTIL) / len(UTIL)
  for i in range(N):
    g_theta = sum((UTIL[2 * b] - UTIL[2 * b + 1]) / 2 * eps[b, i] for b in range(B)) / B
    g_sigma = sum(((UTIL[2 * b] + UTIL[2 * b + 1]) / 2 - ubar) * (eps[b, i] ** 2 - state.sigma[i] ** 2) / state.sigma[i] for b in range(B)) / B
    m = (1 - cfg.beta1) * -g_theta
    v = (1 - cfg.beta2) * g_theta**2
    a = cfg.lr * math.sqrt(1 - cfg.beta2) / (1 - cfg.beta1)
    assert new.theta[i] == pytest.approx(state.theta[i] - a * m / (math.sqrt(v) + cfg.epsilon), abs=1e-12)
    s = state.sigma[i] + 0.2 * g_sigma
    assert new.sigma[i] == pytest.approx(min(max(s, 0.8 * state.sigma[i]), 1.2 * state.sigma[i]), abs=1e-12)
  assert new.t == 1


def test_snes_tell_is_the_papers_update():
  """Schaul et al. 2011: rank utilities u_k = max(0, ln(λ/2+1) − ln k)/Σ − 1/λ, ∇μ = Σ u_k z_k,
  ∇σ = Σ u_k (z_k² − 1), μ + η_μ σ∇μ, σ·exp(η_σ/2 ∇σ) with η_σ = (3 + ln d)/(5√d)."""
  cfg = ESConfig(name="snes", lr=1.0, sigma=0.3)
  state = snes.ESState.init(np.array([0.5, -1.0, 2.0]), cfg)
  new = snes.tell(state, EPS, UTIL, cfg)
  lam = 2 * B
  order = sorted(range(lam), key=lambda j: -UTIL[j])  # best first
  raw = [max(0.0, math.log(lam / 2 + 1) - math.log(k + 1)) for k in range(lam)]
  u = {j: raw[k] / sum(raw) - 1 / lam for k, j in enumerate(order)}
  z = {j: (EPS[j // 2] if j % 2 == 0 else -EPS[j // 2]) for j in range(lam)}
  eta_sigma = (3 + math.log(N)) / (5 * math.sqrt(N))
  for i in range(N):
    grad_mu = sum(u[j] * z[j][i] for j in range(lam))
    grad_sigma = sum(u[j] * (z[j][i] ** 2 - 1) for j in range(lam))
    assert new.theta[i] == pytest.approx(state.theta[i] + 1.0 * state.sigma[i] * grad_mu, abs=1e-12)
    assert new.sigma[i] == pytest.approx(state.sigma[i] * math.exp(eta_sigma / 2 * grad_sigma), abs=1e-12)
  assert abs(sum(u.values())) < 1e-12  # the utilities sum to zero


def test_cmaes_tell_is_the_tutorials_update_with_a_diagonal_covariance():
  """Hansen's tutorial (arXiv:1604.00772, Table 1, eqs. 41–47), C diagonal, sep-CMA's (n+2)/3 rates; the
  state after one step from σ 0.3, C = 1, zero paths (t = 0)."""
  cfg = ESConfig(name="cmaes", sigma=0.3)
  state = cmaes.ESState.init(np.array([0.5, -1.0, 2.0]), cfg)
  state.c = np.array([1.0, 0.5, 2.0])  # a covariance already adapted, so that √C shows in the update
  new = cmaes.tell(state, EPS, UTIL, cfg)
  n, lam = N, 2 * B
  mu = lam // 2
  w = [math.log(mu + 0.5) - math.log(i + 1) for i in range(mu)]
  w = [x / sum(w) for x in w]
  mu_eff = 1 / sum(x * x for x in w)
  c_sigma = (mu_eff + 2) / (n + mu_eff + 5)
  d_sigma = 1 + 2 * max(0, math.sqrt((mu_eff - 1) / (n + 1)) - 1) + c_sigma
  c_c = (4 + mu_eff / n) / (n + 4 + 2 * mu_eff / n)
  c_1 = 2 / ((n + 1.3) ** 2 + mu_eff) * (n + 2) / 3
  c_mu = min(1 - c_1, 2 * (mu_eff - 2 + 1 / mu_eff) / ((n + 2) ** 2 + mu_eff) * (n + 2) / 3)
  chi = math.sqrt(n) * (1 - 1 / (4 * n) + 1 / (21 * n * n))
  order = sorted(range(lam), key=lambda j: -UTIL[j])[:mu]
  z = [[(EPS[j // 2][i] if j % 2 == 0 else -EPS[j // 2][i]) for i in range(n)] for j in order]
  y = [[math.sqrt(state.c[i]) * zk[i] for i in range(n)] for zk in z]
  y_w = [sum(w[k] * y[k][i] for k in range(mu)) for i in range(n)]
  z_w = [sum(w[k] * z[k][i] for k in range(mu)) for i in range(n)]
  p_sigma = [math.sqrt(c_sigma * (2 - c_sigma) * mu_eff) * z_w[i] for i in range(n)]
  norm = math.sqrt(sum(p * p for p in p_sigma))
  sigma = 0.3 * math.exp(c_sigma / d_sigma * (norm / chi - 1))
  h = 1.0 if norm / math.sqrt(1 - (1 - c_sigma) ** 2) < (1.4 + 2 / (n + 1)) * chi else 0.0
  p_c = [h * math.sqrt(c_c * (2 - c_c) * mu_eff) * y_w[i] for i in range(n)]
  for i in range(n):
    c = (1 - c_1 - c_mu) * state.c[i] + c_1 * (p_c[i] ** 2 + (1 - h) * c_c * (2 - c_c) * state.c[i]) + c_mu * sum(w[k] * y[k][i] ** 2 for k in range(mu))
    assert new.theta[i] == pytest.approx(state.theta[i] + 0.3 * y_w[i], abs=1e-12)
    assert new.c[i] == pytest.approx(c, abs=1e-12)
    assert new.p_sigma[i] == pytest.approx(p_sigma[i], abs=1e-12) and new.p_c[i] == pytest.approx(p_c[i], abs=1e-12)
  assert new.sigma == pytest.approx(sigma, abs=1e-12) and new.t == 1


@pytest.mark.parametrize("name", ["openai", "pgpe", "snes", "cmaes"])
def test_every_algorithm_climbs_a_quadratic(name):
  """f(θ) = −‖θ − c‖² from θ = 0, 16 parameters, 8 pairs, 150 generations, centered ranks: the distance to
  the optimum falls to under a fifth of where it started."""
  module = ALGORITHMS[name]
  cfg = ESConfig(name=name, pairs=8, sigma=0.3, lr={"openai": 0.1, "pgpe": 0.1, "snes": 1.0, "cmaes": 0.01}[name], weight_decay=0.0)
  rng = np.random.default_rng(0)
  c = np.linspace(-1, 1, 16)
  state = module.ESState.init(np.zeros(16), cfg)
  for _ in range(150):
    eps, candidates = module.ask(state, rng, cfg)
    state = module.tell(state, eps, centered_ranks(-((candidates - c) ** 2).sum(1)), cfg)
  assert np.linalg.norm(state.theta - c) < 0.2 * np.linalg.norm(c)


def _cfg(overrides: list[str]):
  register()
  with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
    return OmegaConf.to_object(compose("config", overrides))


@pytest.mark.parametrize("name", ["pgpe", "snes", "cmaes"])
def test_training_with_each_algorithm_checkpoints_and_resumes_exactly(name, tmp_path):
  """es=NAME trains a tiny Hopper run; stopped at generation 2 and resumed to 4 it ends where the run
  straight to 4 ends: the same centre, the same ES state in the last checkpoint, the same results."""
  base = [f"es={name}", "replications=2", "es.pairs=2", "env.max_steps=25", "checkpoint_every=1", "device=cpu", "quiet=true"]
  run(_cfg([*base, "max_generations=4"]), str(tmp_path / "straight"))
  run(_cfg([*base, "max_generations=2"]), str(tmp_path / "cut"))
  records = resume.load(str(tmp_path / "cut"))
  run(resume.resolve(records, ["max_generations=4"], False), str(tmp_path / "cut"), records)
  for seed in (1, 2):
    a, b = (read(str(tmp_path / d / f"seed_{seed}.mcap")) for d in ("straight", "cut"))
    assert a.run["config"]["es"]["name"] == name
    assert a.checkpoints[-1]["es"] == b.checkpoints[-1]["es"] and set(a.checkpoints[-1]["es"]) >= {"theta", "sigma"}
    assert {k: v for k, v in a.summary.items() if k != "wall_time"} == {k: v for k, v in b.summary.items() if k != "wall_time"}
