"""A condition's replications as one file of plain arrays: what a study's results need, without its logs.

A dataset file is numpy's ``.npz`` (a zip of ``.npy`` arrays) that ``np.load(path, allow_pickle=False)``
reads; ``warpevo-export --dataset`` writes one per condition and ``warpevo-report`` reads them as it reads run
dirs. Per replication it keeps its run config, its best post-evaluated policy (θ and normaliser, exact), its
result (best post-evaluation fitness and generation, steps, generations) and its training curve; with
``--episodes`` also what its best policy does (``warpevo.tools.behaviours``: the class of most of its
episodes and the mean descriptors per command). Arrays (R replications, G kept generations in all):

| array | shape | what |
|---|---|---|
| ``format`` | () | ``FORMAT`` |
| ``configs``, ``versions`` | () | JSON lists, one resolved config / versions object per replication |
| ``seed``, ``steps``, ``generations``, ``best_post_generation`` | (R,) | int64 |
| ``best_post_fitness``, ``wall_time`` | (R,) | float64, as logged |
| ``theta``, ``norm_mean``, ``norm_std`` | (R, nparam), (R, nobs), (R, nobs) | the best post-evaluated policy, its logged dtype |
| ``rows`` | (R + 1,) | replication r's kept generations are ``rows[r]:rows[r + 1]`` of the arrays below |
| ``generation``, ``generation_steps`` | (G,) | int64 |
| ``generation_best_post_fitness`` | (G,) | float64: the running best post-evaluation fitness (NaN before the first) |
| ``generation_returns`` | (G, 2) | mean training return per commanded behaviour |
| ``generation_fitness_mean``, ``generation_length_mean`` | (G,) | the generation's mean fitness and episode length |
| ``behaviour_episodes`` | () | episodes per command of the replay below (0: none stored) |
| ``behaviour_majority`` | (R, 2) | per command, the class of most episodes (``mixed`` if none has more than half) |
| ``behaviour_counts`` | (R, 2, classes) | episodes per class, in the order of its robot's classes (``warpevo.envs.CLASS_RULES``) |
| ``behaviour_means`` | (R, 2, measures) | descriptor means, in ``warpevo.descriptors.MEASURES`` order |

The kept generations are every ``every``-th, the last ``tail`` (so returns over a window of up to ``tail``
generations are exact) and every one at which the running best post-evaluation fitness changed (a step
function: these keep its curve exact).
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np

from warpevo import descriptors, envs
from warpevo.config import from_dict
from warpevo.files import write_with
from warpevo.log.arrays import encode
from warpevo.log.reader import RunRecord
from warpevo.policies import best_policy

FORMAT = "warpevo.Dataset/1"
EVERY = 10
"""Default: keep every 10th generation of each curve."""
TAIL = 150
"""Default: keep each replication's last 150 generations (warpevo-report's default --window)."""
_GENERATION = {  # kept column: (log field, dtype)
  "generation": ("generation", np.int64),
  "generation_steps": ("steps", np.int64),
  "generation_best_post_fitness": ("best_post_fitness", np.float64),
  "generation_fitness_mean": ("fitness_mean", np.float64),
  "generation_length_mean": ("length_mean", np.float64),
}


def kept(generations: list[dict], every: int, tail: int) -> list[int]:
  """Indices of the generations a dataset keeps (see the module docstring)."""
  n = len(generations)
  best = [g["best_post_fitness"] for g in generations]
  changed = {i for i in range(n) if i == 0 or best[i] != best[i - 1]}
  return sorted({i for i in range(n) if (i + 1) % every == 0} | set(range(max(n - tail, 0), n)) | changed)


def _value(x) -> float:
  return np.nan if x is None else x


def write(path: str, recs: list[RunRecord], behaviours=None, every: int = EVERY, tail: int = TAIL) -> None:
  """Writes `recs` (one condition's finished replications) and optionally their replayed ``behaviours``
  (a ``warpevo.tools.behaviours.Behaviours`` in the same order) to `path`; atomic (``warpevo.files``)."""
  policies, runs, summaries = [], [], []
  for rec in recs:
    policy = best_policy(rec)
    if rec.summary is None or rec.run is None or policy is None:
      raise ValueError(f"{rec.path}: not a finished run (no summary): a dataset holds results")
    policies.append(policy)
    runs.append(rec.run)
    summaries.append(rec.summary)
  rows = [kept(rec.generations, every, tail) for rec in recs]
  gens = [rec.generations[i] for rec, idx in zip(recs, rows) for i in idx]
  arrays: dict[str, Any] = {
    "format": np.array(FORMAT),
    "configs": np.array(json.dumps([rec.config for rec in recs])),
    "versions": np.array(json.dumps([run.get("versions", {}) for run in runs])),
    "seed": np.array([run["seed"] for run in runs], np.int64),
    "steps": np.array([s["steps"] for s in summaries], np.int64),
    "generations": np.array([s["generations"] for s in summaries], np.int64),
    "best_post_generation": np.array([s["best_post_generation"] for s in summaries], np.int64),
    "best_post_fitness": np.array([s["best_post_fitness"] for s in summaries], np.float64),
    "wall_time": np.array([s["wall_time"] for s in summaries], np.float64),
    "theta": np.stack([p[0] for p in policies]),
    "norm_mean": np.stack([p[1] for p in policies]),
    "norm_std": np.stack([p[2] for p in policies]),
    "rows": np.cumsum([0] + [len(r) for r in rows]).astype(np.int64),
    "generation_returns": np.array([[_value(x) for x in g["returns_by_behaviour"]] for g in gens], np.float64).reshape(-1, 2),
    "behaviour_episodes": np.array(0 if behaviours is None else behaviours.episodes, np.int64),
  }
  for name, (field, dtype) in _GENERATION.items():
    arrays[name] = np.array([_value(g.get(field)) for g in gens], dtype)
  if behaviours is not None:
    classes = behaviours.classes.names
    arrays["behaviour_majority"] = np.array(behaviours.majority, str)
    arrays["behaviour_counts"] = np.array([[[c[k] for k in classes] for c in rep] for rep in behaviours.counts], np.int64)
    arrays["behaviour_means"] = np.array([[[m[k] for k in descriptors.MEASURES] for m in rep] for rep in behaviours.means], np.float64)
  write_with(path, lambda f: np.savez_compressed(f, **arrays))


def is_dataset(path: str) -> bool:
  """Whether `path` is a dataset file (an exported policy, say, is another npz)."""
  try:
    with np.load(path, allow_pickle=False) as z:
      return "format" in z.files and str(z["format"]) == FORMAT
  except (OSError, ValueError):
    return False


def read(path: str):
  """(records, behaviours or None) from a dataset file: each replication as a ``RunRecord`` whose run,
  kept generations and summary are the dataset's (``path`` ``FILE#seed_<seed>``), so that everything that
  reads results from logs reads them from here."""
  from warpevo.tools.behaviours import Behaviours

  with np.load(path, allow_pickle=False) as z:
    if "format" not in z.files or str(z["format"]) != FORMAT:
      raise ValueError(f"{path!r} is not a warpevo dataset ({FORMAT})")
    a = {k: z[k] for k in z.files}
  configs, versions = json.loads(str(a["configs"])), json.loads(str(a["versions"]))
  recs = []
  for r, seed in enumerate(a["seed"].tolist()):
    lo, hi = a["rows"][r], a["rows"][r + 1]
    gens = []
    for i in range(lo, hi):
      g = {field: _none(a[name][i]) for name, (field, _) in _GENERATION.items()}
      g["returns_by_behaviour"] = [_none(x) for x in a["generation_returns"][i]]
      gens.append(g)
    summary = {
      "seed": seed,
      "best_post_fitness": float(a["best_post_fitness"][r]),
      "best_post_generation": int(a["best_post_generation"][r]),
      "steps": int(a["steps"][r]),
      "generations": int(a["generations"][r]),
      "wall_time": float(a["wall_time"][r]),
      "best_post_theta": encode(a["theta"][r]),
      "best_post_norm_mean": encode(a["norm_mean"][r]),
      "best_post_norm_std": encode(a["norm_std"][r]),
    }
    run = {"config": configs[r], "versions": versions[r], "replication": r, "seed": seed, "nparam": a["theta"].shape[1], "nobs": a["norm_mean"].shape[1]}
    recs.append(RunRecord(path=f"{path}#seed_{seed}", run=run, generations=gens, summary=summary))
  behaviours = None
  if int(a["behaviour_episodes"]) > 0:
    env = from_dict(configs[0]).env
    classes = envs.spec(env).classes
    counts = [[dict(zip(classes.names, map(int, c))) for c in rep] for rep in a["behaviour_counts"]]
    means = [[dict(zip(descriptors.MEASURES, map(float, m))) for m in rep] for rep in a["behaviour_means"]]
    behaviours = Behaviours(env.name, classes, a["behaviour_majority"].tolist(), counts, means, int(a["behaviour_episodes"]))
  return recs, behaviours


def _none(x):
  """A stored value as the log has it: NaN as None, numpy scalars as Python ones."""
  x = x.item()
  return None if isinstance(x, float) and np.isnan(x) else x
