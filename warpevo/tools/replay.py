"""``warpevo-replay RUN.mcap``: re-simulates a run's best policy (best post-evaluation) for each behaviour.

Prints the returns of the post-evaluation episodes (on the CPU, a CPU run's are reproduced exactly), the
behaviour-differentiation matrix, the modularity analysis (see warpevo.analysis) and, per commanded
behaviour, what the robot did: the episodes of each behaviour class and the mean descriptors (see
warpevo.descriptors), and writes into
``--out`` (default: beside the log, ``replay_seed_<seed>/``): ``behaviour_<b>.gif`` and
``behaviour_<b>.png`` (a filmstrip) per behaviour, ``modularity.png`` (heat-map) and ``replay.json``.
Rendering is headless with MuJoCo's EGL backend (``MUJOCO_GL=egl``: Mesa's software EGL without a GPU,
the NVIDIA driver's with one); ``--no-render`` skips it.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path
from typing import TYPE_CHECKING

os.environ.setdefault("MUJOCO_GL", "egl")  # read when mujoco is first imported: before warpevo's imports

import numpy as np

from warpevo.log.reader import RunRecord, read
from warpevo.policies import best_policy

if TYPE_CHECKING:
  from warpevo.config import Config
  from warpevo.envs import EnvSpec
  from warpevo.network import NetworkSpec

FRAMES = 8  # filmstrip frames


def render(mjm, qpos: np.ndarray, path_gif: Path, path_png: Path, every: int = 4, size=(240, 320)) -> None:
  import mujoco
  from PIL import Image

  d = mujoco.MjData(mjm)
  renderer = mujoco.Renderer(mjm, *size)
  cam = mujoco.MjvCamera()
  cam.distance, cam.elevation, cam.azimuth = 4.0, -15.0, 90.0
  frames = []
  for q in qpos[::every]:
    d.qpos[:] = q
    mujoco.mj_forward(mjm, d)
    cam.lookat[:] = d.xpos[1]
    renderer.update_scene(d, camera=cam)
    frames.append(Image.fromarray(renderer.render()))
  renderer.close()
  frames[0].save(path_gif, save_all=True, append_images=frames[1:], duration=int(1000 * 0.0165 * every), loop=0)
  pick = [frames[i] for i in np.linspace(0, len(frames) - 1, min(FRAMES, len(frames))).astype(int)]
  strip = Image.new("RGB", (size[1] * len(pick), size[0]))
  for i, f in enumerate(pick):
    strip.paste(f, (i * size[1], 0))
  strip.save(path_png)


def heatmap(usage: dict, path: Path) -> None:
  import matplotlib

  matplotlib.use("Agg")
  import matplotlib.pyplot as plt

  cols = [("activation", "mean |a|")] + ([("gate", "mean gate")] if "gate" in usage else [])
  fig, axes = plt.subplots(1, len(cols), figsize=(3 * len(cols), 6), squeeze=False)
  for ax, (key, title) in zip(axes[0], cols):
    im = ax.imshow(usage[key], aspect="auto", cmap="viridis")
    ax.set_xticks([0, 1], ["behaviour 1", "behaviour 2"])
    ax.set_ylabel("hidden unit")
    ax.set_title(title)
    fig.colorbar(im, ax=ax)
  fig.tight_layout()
  fig.savefig(path, dpi=110)
  plt.close(fig)


def _episodes(seed: int, cfg: Config, env: EnvSpec, net: NetworkSpec, policy: tuple, post: int, episodes: int, device: str) -> tuple:
  """The run's best policy replayed: its post-evaluation's episodes (the run's own seeds), then more up to
  `episodes` per behaviour; returns the rollout, its result, the trajectory and each world's behaviour."""
  from warpevo.envs import BEHAVIOURS
  from warpevo.replication import post_seeds
  from warpevo.rollout import Rollout, Trajectory

  theta, mean, std, _ = policy
  extra = max(episodes - post // BEHAVIOURS, 0) * BEHAVIOURS  # the post-evaluation alternates the behaviours
  n = post + extra
  r = Rollout(env, cfg.env, cfg.physics, net, n, device, cfg.rollout)
  reset_seed, noise_seed = post_seeds(seed, post)
  rng = np.random.default_rng(seed + 7)
  behaviour = np.concatenate([np.arange(post) % BEHAVIOURS, np.arange(extra) % BEHAVIOURS])
  traj = Trajectory()
  res = r.evaluate(
    np.tile(theta, (n, 1)),
    behaviour,
    np.concatenate([reset_seed, rng.integers(2**31 - 1, size=extra)]),
    np.concatenate([noise_seed, rng.integers(2**31 - 1, size=extra)]),
    norm_mean=mean[None],
    norm_std=std[None],
    action_noise=cfg.network.action_noise,
    trajectory=traj,
  )
  return r, res, traj, behaviour


def replay(run: str | RunRecord, out: str | None, device: str, episodes: int, draw: bool) -> dict:
  """Replays `run` (a log's path, or a record: a dataset's) for `episodes` episodes per behaviour on `device`;
  the result printed by main and written to ``replay.json`` in `out`, with the figures if `draw`."""
  from warpevo import analysis, descriptors, envs, physics
  from warpevo.config import from_dict
  from warpevo.envs import BEHAVIOURS
  from warpevo.envs.layout import policy_network

  rec = read(run) if isinstance(run, str) else run
  path = rec.path
  if rec.run is None:
    raise ValueError(f"{path!r} is not a readable warpevo run log ({rec.truncated})")
  policy = best_policy(rec)
  if policy is None:
    raise ValueError(f"{path!r} holds no post-evaluated policy yet")
  theta, mean, std, logged = policy
  cfg = from_dict(rec.config)
  env = envs.spec(cfg.env)
  net = policy_network(env, cfg.physics, cfg.network)
  post = cfg.strategy.post_episodes
  r, res, traj, behaviour = _episodes(rec.run["seed"], cfg, env, net, policy, post, episodes, device)
  m = analysis.behaviour_matrix(res.term_sums, behaviour, r.weights)
  obs = [np.concatenate([traj.world(w)["obs"] for w in np.flatnonzero(behaviour == b)]) for b in range(BEHAVIOURS)]
  usage = analysis.unit_usage(net, theta, mean, std, obs)
  described = descriptors.describe(res.descriptors, res.lengths, res.reasons)
  result = {
    "run": path,
    "behaviours": descriptors.summary(env.classes, behaviour, described),
    "post_evaluation_returns": res.returns[:post].tolist(),
    "post_evaluation_fitness": float(res.returns[:post].mean()),
    "logged_best_post_fitness": logged,
    "lengths": res.lengths.tolist(),
    "behaviour_matrix": m.tolist(),
    "differentiation": analysis.differentiation(m),
    "separation_activation": analysis.separation(usage["activation"]),
    "separation_gate": analysis.separation(usage["gate"]) if "gate" in usage else None,
  }
  outdir = Path(out) if out else Path(path.split("#")[0]).parent / f"replay_seed_{rec.run['seed']}"
  outdir.mkdir(parents=True, exist_ok=True)
  heatmap(usage, outdir / "modularity.png")
  if draw:
    lit = physics.load_model(env, cfg.physics)  # the rollout's model has no lights: MJWarp need not place them
    for b in range(BEHAVIOURS):
      w = int(np.flatnonzero(behaviour == b)[0])
      render(lit, traj.world(w)["qpos"], outdir / f"behaviour_{b + 1}.gif", outdir / f"behaviour_{b + 1}.png")
  (outdir / "replay.json").write_text(json.dumps(result, indent=2))
  result["out"] = str(outdir)
  return result


def main(argv: list[str] | None = None) -> int:
  p = argparse.ArgumentParser(prog="warpevo-replay", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
  p.add_argument("run", help="a seed_<seed>.mcap file")
  p.add_argument("--out", help="output directory")
  p.add_argument("--device", default="cpu", help="cpu (default) or cuda:N")
  p.add_argument("--episodes", type=int, default=8, help="episodes per behaviour for the matrix and modularity (the post-evaluation's first)")
  p.add_argument("--no-render", action="store_true")
  a = p.parse_args(argv)
  if not os.path.isfile(a.run):
    print(f"warpevo-replay: error: no such file: {a.run!r}", file=sys.stderr)
    return 2
  try:
    res = replay(a.run, a.out, a.device, a.episodes, not a.no_render)
  except ValueError as e:
    print(f"warpevo-replay: error: {e}", file=sys.stderr)
    return 2
  print(
    f"post-evaluation returns: {', '.join(f'{x:.2f}' for x in res['post_evaluation_returns'])} (fitness {res['post_evaluation_fitness']:.2f}; logged {res['logged_best_post_fitness']})"
  )
  m = res["behaviour_matrix"]
  print("behaviour matrix (rows: commanded, columns: reward of behaviour 1, 2):")
  for c in range(2):
    print(f"  behaviour {c + 1}: {m[c][0]:10.2f} {m[c][1]:10.2f}")
  print(
    f"differentiation {res['differentiation']:.2f}; unit separation {res['separation_activation']:.3f}"
    + (f", gate separation {res['separation_gate']:.3f}" if res["separation_gate"] is not None else "")
  )
  for b, s in enumerate(res["behaviours"]):
    d = s["means"]
    classes = ", ".join(f"{c} {k}" for c, k in s["classes"].items() if k)
    print(
      f"behaviour {b + 1} ({sum(s['classes'].values())} episodes): {classes}; displacement ({d['dx']:+.2f}, {d['dy']:+.2f}) m, heading {d['heading']:+.0f}°,"
      f" path {d['path']:.2f} m, height mean {d['height_mean']:+.3f} / max {d['height_max']:.3f} m, hops {d['hops']:.1f}, tilt {d['tilt_mean']:.1f}°"
    )
  print(f"written: {res['out']}")
  return 0


if __name__ == "__main__":
  sys.exit(main())
