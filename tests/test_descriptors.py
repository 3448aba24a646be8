"""Behaviour descriptors against values computed from a recorded trajectory, and the classes against
hand-made episodes."""

import numpy as np
import pytest
from conftest import make_rollout, random_params

from warpevo import descriptors, envs
from warpevo.config import EnvConfig
from warpevo.rollout import REASONS, Trajectory


def _expected(r, traj: Trajectory, w: int) -> dict[str, float]:
  """Descriptors of world w from its recorded qpos (the state after each live step's physics) and the feet
  contacts its next observation saw, in numpy."""
  L = r.layout
  live = np.array([m[w] for m in traj.live])
  T = int(live.sum())
  qpos = np.array([q[w] for q in traj.qpos])[:T]
  if r.env.root_kind == 0:  # planar: slide x, slide z, hinge y
    pos = np.stack([L.root_offset[0] + qpos[:, 0], np.full(T, L.root_offset[1]), L.root_offset[2] + qpos[:, 1]], 1)
    start = np.array(L.root_offset)
    tilt = np.abs(qpos[:, 2])  # the hinge is the pitch (|pitch| < 1 rad before the fall)
  else:
    pos, start = qpos[:, :3], r.mjm.qpos0[:3]
    qw, qx, qy, qz = qpos[:, 3:7].T
    tilt = np.abs(np.arctan2(2 * (qw * qx + qy * qz), 1 - 2 * (qx * qx + qy * qy)))
  base = 8 + 2 * L.nact
  # Step t's descriptors see the contacts of observation t + 1; the batch's last observation is the rollout's
  # current one (no step recorded it).
  observed = [*traj.obs, r.arrays.obs.numpy()][1 : T + 1]
  feet = np.array([o[w, base : base + L.nfeet] for o in observed]).max(1)
  grounded = np.concatenate([[1.0], feet])
  xy = np.vstack([start[:2], pos[:, :2]])
  height = pos[:, 2] - start[2]
  dx, dy = pos[-1, 0] - start[0], pos[-1, 1] - start[1]
  return {
    "dx": dx,
    "dy": dy,
    "distance": np.hypot(dx, dy),
    "path": np.linalg.norm(np.diff(xy, axis=0), axis=1).sum(),
    "height_mean": height.mean(),
    "height_max": max(height.max(), 0.0),
    "hops": int(np.sum((grounded[1:] == 0) & (grounded[:-1] != 0))),
    "tilt_mean": np.degrees(tilt.mean()),
    "length": T,
  }


@pytest.mark.parametrize("env", ["hopper", "ant"])
def test_descriptors_match_the_recorded_trajectory(env):
  """Random policies for 120 steps (Hoppers fall and hop, Ants wander): every descriptor of every world
  equals the one computed from the episode's recorded states; the trajectory's own episode ends are used."""
  n = 6
  r = make_rollout(env, n, max_steps=120)
  params = random_params(r.net, n, seed=5, scale=0.5)
  s = np.arange(n)
  traj = Trajectory()
  res = r.evaluate(params, s % 2, s + 30, s + 60, action_noise=0.05, trajectory=traj)
  d = descriptors.describe(res.descriptors, res.lengths, res.reasons)
  hops = 0
  for w in range(n):
    want = _expected(r, traj, w)
    hops += want["hops"]
    for name, value in want.items():
      np.testing.assert_allclose(d[name][w], value, rtol=1e-4, atol=2e-4, err_msg=f"{env} world {w} {name}")
  if env == "hopper":
    assert hops > 0, "random Hoppers leave the ground at least once"
  assert np.all(d["path"] >= d["distance"] - 1e-5)


def _episodes(**columns) -> dict[str, np.ndarray]:
  n = len(next(iter(columns.values())))
  base = {name: np.zeros(n) for name in descriptors.NAMES}
  base["reason"] = np.full(n, REASONS.index("timeout"))
  base |= {k: np.asarray(v) for k, v in columns.items()}
  base["distance"] = np.hypot(base["dx"], base["dy"])
  base["heading"] = np.degrees(np.arctan2(base["dy"], base["dx"]))
  return base


def classes(name: str) -> envs.Classes:
  return envs.spec(EnvConfig(name=name, reward_variant="progress" if name in ("walker2d", "half_cheetah") else "paper")).classes


def test_hopper_classes():
  d = _episodes(dx=[5.0, 0.99, -0.99, -3.0, 8.0], reason=[2, 2, 2, 2, REASONS.index("fell")])
  got = descriptors.classify(classes("hopper"), np.array([0, 1, 1, 1, 0]), d)
  assert got.tolist() == ["forward", "in place", "in place", "backward", "falls"]


def test_ant_classes_follow_the_commanded_heading():
  """45° left for behaviour 1, 45° right for behaviour 2, ±22.5° either side; a short walk stays."""
  angle = np.radians([45.0, 20.0, -45.0, -45.0, 60.0, 0.0])
  dist = np.array([10.0, 10.0, 10.0, 10.0, 10.0, 0.5])
  d = _episodes(dx=dist * np.cos(angle), dy=dist * np.sin(angle))
  got = descriptors.classify(classes("ant"), np.array([0, 0, 1, 0, 0, 1]), d)
  assert got.tolist() == ["commanded heading", "another heading", "commanded heading", "another heading", "commanded heading", "stays"]


def test_summary_counts_every_episode_once():
  d = _episodes(dx=[5.0, 0.2, -2.0, 3.0])
  s = descriptors.summary(classes("hopper"), np.array([0, 1, 1, 0]), d)
  assert s[0]["classes"] == {"forward": 2, "in place": 0, "backward": 0, "falls": 0}
  assert s[1]["classes"] == {"forward": 0, "in place": 1, "backward": 1, "falls": 0}
  assert s[0]["means"]["dx"] == pytest.approx(4.0) and s[1]["means"]["dx"] == pytest.approx(-0.9)
  for robot in ("walker2d", "half_cheetah"):  # forward and backward, commanded
    s = descriptors.summary(classes(robot), np.array([0, 1, 1, 0]), d)
    assert classes(robot).commanded == ("forward", "backward") and s[1]["classes"]["backward"] == 1
