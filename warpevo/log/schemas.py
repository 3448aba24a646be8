"""The MCAP channels of a warpevo run and their JSON schemas, versioned here and nowhere else.

Every message is JSON (message encoding ``json``) on a channel whose schema (encoding ``jsonschema``) is
named ``warpevo.<Name>/v<SCHEMA_VERSION>``. Log time is nanoseconds since the Unix epoch.
"""

from __future__ import annotations

import json

SCHEMA_VERSION = 5

_ARRAY = {
  "type": "object",
  "required": ["dtype", "shape", "data"],
  "properties": {
    "dtype": {"type": "string", "description": "numpy dtype string, little-endian (<f8, <f4, <i8, <i4)"},
    "shape": {"type": "array", "items": {"type": "integer"}},
    "data": {"type": "string", "description": "base64 of the array's little-endian bytes, C order"},
  },
}
_NUMBER = {"type": ["number", "null"]}

CHANNELS: dict[str, dict] = {
  "/run": {
    "name": "Run",
    "required": ["config", "versions", "seed", "nparam", "nobs"],
    "description": "Once at start: the fully resolved config, versions and this replication's identity.",
    "properties": {
      "config": {
        "type": "object",
        "description": "the resolved config (warpevo/conf/ + overrides); from v5 with its robot whole (env.robot), before it the robot is the package's of env.name",
      },
      "versions": {"type": "object", "description": "warpevo, warp, mujoco, mujoco_warp, numpy, python, device name"},
      "replication": {"type": "integer", "description": "index of this replication in its batch"},
      "seed": {"type": "integer"},
      "nparam": {"type": "integer"},
      "nobs": {"type": "integer"},
      "terms": {"type": "array", "items": {"type": "string"}, "description": "reward term names"},
    },
  },
  "/generation": {
    "name": "Generation",
    "required": ["generation", "steps", "fitness_best", "post_fitness", "best_post_fitness", "returns_by_behaviour", "reasons", "failed", "wall"],
    "description": "Per generation: fitness statistics, returns, terms, lengths, terminations, timings.",
    "properties": {
      "generation": {"type": "integer", "description": "generations completed, counting this one"},
      "steps": {"type": "integer", "description": "live episode steps so far (training + post-evaluation)"},
      "fitness_best": _NUMBER,
      "fitness_mean": _NUMBER,
      "fitness_centroid": _NUMBER,
      "post_fitness": {"type": ["number", "null"], "description": "post-evaluation fitness measured in this batch (of the previous generation's choice)"},
      "post_behaviours": {
        "type": ["array", "null"],
        "description": "per commanded behaviour, what the post-evaluation episodes did: means (descriptor means, warpevo.descriptors.NAMES) and classes (episodes per behaviour class); v2",
      },
      "best_fitness": _NUMBER,
      "best_post_fitness": _NUMBER,
      "returns_by_behaviour": {"type": "array", "items": _NUMBER, "description": "mean training return per behaviour"},
      "term_sums": {"type": "object", "description": "mean episode sum of each reward term (unweighted)"},
      "length_mean": _NUMBER,
      "reasons": {"type": "object", "description": "training episodes by termination reason"},
      "failed": {"type": "integer", "description": "episodes with non-finite state or a buffer overflow"},
      "es_step": {"type": "boolean", "description": "whether the ES stepped: false when every training episode failed; v3"},
      "failed_in_a_row": {"type": "integer", "description": "generations in a row, up to this one, with no ES step; v3"},
      "ls_limit": {
        "type": "integer",
        "description": "episodes in which the solver's line search hit physics.ls_iterations at least once (absent in older logs)",
      },
      "wall": {
        "type": "object",
        "description": "seconds: generation (since this replication's previous one ended), rollout (this step's batch, shared), es, total",
      },
    },
  },
  "/checkpoint": {
    "name": "Checkpoint",
    "required": [
      "generation",
      "steps",
      "training",
      "post_evaluations",
      "theta",
      "norm_sum",
      "norm_sumsq",
      "norm_count",
      "rng",
      "pending",
      "best",
    ],
    "description": "Everything needed to continue: ES state, normaliser, RNG state, best records.",
    "properties": {
      "generation": {"type": "integer"},
      "steps": {"type": "integer"},
      "training": {"type": "boolean", "description": "still evolving (false once the budget is spent)"},
      "post_evaluations": {"type": "integer"},
      "failed_in_a_row": {"type": "integer", "description": "generations in a row with no ES step (every episode failed); v3"},
      "wall_time": {"type": "number"},
      "theta": _ARRAY | {"description": "the ES's centre (its state's theta)"},
      "es": {"type": "object", "description": "the ES algorithm's state (es.name's ESState): each field an array (see above) or a number; v4"},
      "adam_m": _ARRAY | {"description": "before v4 (OpenAI-ES only): the Adam first moment, now es.m"},
      "adam_v": _ARRAY | {"description": "before v4: the Adam second moment, now es.v"},
      "adam_t": {"type": "integer", "description": "before v4: Adam steps taken, now es.t"},
      "norm_sum": _ARRAY,
      "norm_sumsq": _ARRAY,
      "norm_count": {"type": "number"},
      "rng": {"type": "object", "description": "numpy PCG64 bit generator state (its integers as strings)"},
      "pending": {"type": ["object", "null"], "description": "the individual awaiting post-evaluation: theta, generation"},
      "best": {"type": "object", "description": "best training and post-evaluation records"},
    },
  },
  "/rollout": {
    "name": "Rollout",
    "required": ["behaviour", "return", "length", "dt", "torso"],
    "description": "At the end, per behaviour: the best policy's episode, step by step (also shown in Foxglove through /foxglove/transforms).",
    "properties": {
      "behaviour": {"type": "integer", "description": "commanded behaviour, 1 or 2"},
      "return": _NUMBER,
      "length": {"type": "integer"},
      "class": {"type": "string", "description": "behaviour class (its robot's rule: warpevo.envs.CLASS_RULES); v2"},
      "descriptors": {"type": "object", "description": "the episode's behaviour descriptors (warpevo.descriptors.NAMES); v2"},
      "dt": {"type": "number", "description": "seconds per control step"},
      "torso": _ARRAY | {"description": "(length, 6): x, y, z (m), roll, pitch, yaw (rad)"},
      "joints": _ARRAY | {"description": "(length, njoint): actuated joint angles (rad), in action order"},
      "ctrl": _ARRAY | {"description": "(length, nu): actions applied, in [−1, 1]"},
    },
  },
  "/summary": {
    "name": "Summary",
    "required": ["seed", "best_fitness", "best_post_fitness", "steps", "generations"],
    "description": "At the end: the replication's results.",
    "properties": {
      "seed": {"type": "integer"},
      "best_fitness": _NUMBER,
      "best_post_fitness": _NUMBER,
      "best_post_generation": {"type": ["integer", "null"]},
      "steps": {"type": "integer"},
      "generations": {"type": "integer"},
      "wall_time": {"type": "number"},
      "best_post_theta": {"oneOf": [_ARRAY, {"type": "null"}]},
      "best_post_norm_mean": {"oneOf": [_ARRAY, {"type": "null"}]},
      "best_post_norm_std": {"oneOf": [_ARRAY, {"type": "null"}]},
    },
  },
}


def schema_name(topic: str) -> str:
  return f"warpevo.{CHANNELS[topic]['name']}/v{SCHEMA_VERSION}"


def schema_problem(topic: str, name: str) -> str | None:
  """Why a log's schema ``name`` for ``topic`` cannot be read by this warpevo, or None: another schema
  than warpevo's, or a newer version of it (older versions read: their later keys read as absent)."""
  prefix = f"warpevo.{CHANNELS[topic]['name']}/v"
  version = name[len(prefix) :]
  if not name.startswith(prefix) or not version.isdigit():
    return f"channel {topic} has schema {name!r}, not {schema_name(topic)!r}"
  if int(version) > SCHEMA_VERSION:
    return f"written by a newer warpevo (log schema v{version}; this one reads up to v{SCHEMA_VERSION}): upgrade warpevo to read it"
  return None


_JSON_TYPES: dict[str, type | tuple[type, ...]] = {
  "integer": int,
  "number": (int, float),
  "string": str,
  "boolean": bool,
  "object": dict,
  "array": list,
  "null": type(None),
}


def _fits(value, spec: dict) -> bool:
  if "oneOf" in spec:
    return any(_fits(value, s) for s in spec["oneOf"])
  types = spec.get("type")
  if types is None:
    return True
  types = [types] if isinstance(types, str) else types
  return any(isinstance(value, _JSON_TYPES[t]) and not (isinstance(value, bool) and t in ("integer", "number")) for t in types)


def message_problem(topic: str, data) -> str | None:
  """Why a decoded message does not fit its channel's schema (a required key missing, a value of the
  wrong JSON type), or None."""
  c = CHANNELS[topic]
  if not isinstance(data, dict):
    return f"a JSON {type(data).__name__}, not an object"
  missing = [k for k in c["required"] if k not in data]
  if missing:
    return f"no {missing[0]!r}"
  for key, spec in c["properties"].items():
    if key in data and not _fits(data[key], spec):
      return f"{key!r} is {data[key]!r:.40}, not of type {spec.get('type', 'object')}"
  return None


def schema_bytes(topic: str) -> bytes:
  c = CHANNELS[topic]
  return json.dumps(
    {
      "$schema": "https://json-schema.org/draft/2020-12/schema",
      "title": schema_name(topic),
      "description": c["description"],
      "type": "object",
      "properties": c["properties"],
      "required": c["required"],
    }
  ).encode()


# Foxglove's own schema, so its 3D panel shows the best policy's episodes: one message per control step with
# every body's pose in the "world" frame, at the control rate, behaviour 2's episode after behaviour 1's.
FOXGLOVE_TOPIC = "/foxglove/transforms"
FOXGLOVE_TRANSFORMS = "foxglove.FrameTransforms"
_VEC = {"type": "object", "properties": {k: {"type": "number"} for k in "xyz"}}
_QUAT = {"type": "object", "properties": {k: {"type": "number"} for k in "xyzw"}}
_TIME = {"type": "object", "properties": {"sec": {"type": "integer"}, "nsec": {"type": "integer"}}}


def foxglove_bytes() -> bytes:
  transform = {
    "type": "object",
    "properties": {"timestamp": _TIME, "parent_frame_id": {"type": "string"}, "child_frame_id": {"type": "string"}, "translation": _VEC, "rotation": _QUAT},
  }
  return json.dumps({"title": FOXGLOVE_TRANSFORMS, "type": "object", "properties": {"transforms": {"type": "array", "items": transform}}}).encode()
