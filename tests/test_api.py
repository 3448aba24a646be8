"""The Python API and warpevo-export: warpevo.train trains the command's run; a run's best policy in numpy
(warpevo.Policy) takes the actions the rollout's kernels took on the same observations and travels as a
file of plain arrays."""

import numpy as np
import pytest

import warpevo
from warpevo import envs
from warpevo.config import from_dict
from warpevo.envs.layout import policy_network
from warpevo.log.reader import read
from warpevo.rollout import Rollout, Trajectory
from warpevo.tools import export


@pytest.fixture(scope="module")
def log(tmp_path_factory):
  from hydra import compose, initialize_config_dir
  from omegaconf import OmegaConf

  from warpevo.conf import CONF_DIR
  from warpevo.config import register
  from warpevo.job import run

  d = tmp_path_factory.mktemp("policy")
  register()
  with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
    cfg = OmegaConf.to_object(compose("config", ["network=gated", "max_generations=2", "es.pairs=2", "env.max_steps=40", "device=cpu", "quiet=true"]))
  run(cfg, str(d))
  return d / "seed_1.mcap"


def test_act_takes_the_rollouts_actions(log):
  policy = warpevo.Policy.load(str(log))
  cfg = from_dict(read(str(log)).config)
  env = envs.spec(cfg.env)
  assert policy.env == "hopper" and policy.net == policy_network(env, cfg.physics, cfg.network) and policy.net.ngated > 0
  r = Rollout(env, cfg.env, cfg.physics, policy.net, 2, "cpu", cfg.rollout)
  traj = Trajectory()
  mean, std = policy.norm_mean[None], policy.norm_std[None]
  r.evaluate(
    np.tile(policy.theta, (2, 1)), np.array([0, 1]), np.array([3, 4]), np.array([5, 6]), norm_mean=mean, norm_std=std, action_noise=0.0, trajectory=traj
  )
  for w, behaviour in ((0, 1), (1, 2)):
    t = traj.world(w)
    assert len(t["ctrl"]) > 10 and np.all(t["obs"][:, policy.obs_size + behaviour - 1] == 5.0)
    np.testing.assert_allclose(policy.act(t["obs"][:, : policy.obs_size], behaviour), t["ctrl"], atol=1e-5)
  with pytest.raises(ValueError, match="behaviour 3; valid choices: 1, 2"):
    policy.act(t["obs"][0, : policy.obs_size], 3)
  with pytest.raises(ValueError, match=f"observation of length 5; this hopper policy takes {policy.obs_size}"):
    policy.act(np.zeros(5), 1)


def test_export_writes_plain_arrays_that_load_back_the_same_policy(log, tmp_path, capsys):
  out = tmp_path / "best.npz"
  assert export.main([str(log), str(out)]) == 0
  assert capsys.readouterr().out.startswith(f"{out}: hopper policy, 15 observations + behaviour inputs → 50 hidden (25 gated) → 3 actions")
  with np.load(out, allow_pickle=False) as f:
    assert sorted(f.files) == ["env", "fitness", "ngated", "nhidden", "nin", "norm_mean", "norm_std", "nout", "theta"]
  a, b = warpevo.Policy.load(str(log)), warpevo.Policy.load(str(out))
  assert (a.env, a.net, a.fitness) == (b.env, b.net, b.fitness)
  for k in ("theta", "norm_mean", "norm_std"):
    np.testing.assert_array_equal(getattr(a, k), getattr(b, k))
  obs = np.random.default_rng(0).standard_normal((7, a.obs_size))
  np.testing.assert_array_equal(a.act(obs, 2), b.act(obs, 2))


def test_train_from_python_is_the_commands_run(tmp_path):
  """warpevo.train(overrides, out_dir) trains the run warpevo-train trains from the same overrides (the
  same summaries, bit for bit on the CPU), also from a Config; bad values and a directory holding a run are
  refused with the command's line, before anything is written."""
  import json
  import subprocess
  import sys

  from warpevo.cli import check_overrides

  args = ["seed=4", "max_generations=2", "es.pairs=1", "env.max_steps=10", "device=cpu", "quiet=true"]
  got = warpevo.train(args, str(tmp_path / "api"))
  p = subprocess.run([sys.executable, "-m", "warpevo", *args, f"hydra.run.dir={tmp_path / 'cli'}"], capture_output=True, text=True, timeout=600)
  assert p.returncode == 0, p.stderr
  want = json.loads((tmp_path / "cli" / "summary.json").read_text())["replications"]
  again = warpevo.train(check_overrides(args), str(tmp_path / "config"))
  for summaries in (got, want, again):
    for s in summaries:
      s.pop("wall_time")
  assert got == want == again and got[0]["seed"] == 4 and got[0]["generations"] == 2
  with pytest.raises(ValueError, match=r"^es.sigma=0.0 must be > 0$"):
    warpevo.train(["es.sigma=0"], str(tmp_path / "bad"))
  with pytest.raises(ValueError, match="holds a finished run"):
    warpevo.train(args, str(tmp_path / "api"))
  with pytest.raises(ValueError, match="'-m' is warpevo-train's"):
    warpevo.train(["-m", "seed=1,2"], str(tmp_path / "sweep"))
  assert not any((tmp_path / d).exists() for d in ("bad", "sweep"))
