"""A best policy's episode in the run log: its /rollout message (a record's ``rollouts``,
warpevo.log.reader) and its bodies' poses on Foxglove's transforms channel, for Foxglove to show."""

from __future__ import annotations

import numpy as np

from .arrays import encode
from .schemas import FOXGLOVE_TOPIC
from .writer import RunLog


def write_episode(log: RunLog, mjm, layout, max_steps: int, ep: dict, start_ns: int) -> None:
  """One /rollout message and the episode's body poses on Foxglove's transforms channel, timed from
  start_ns at the control rate, behaviour 2 after behaviour 1."""
  import mujoco

  d = mujoco.MjData(mjm)
  torso = np.zeros((ep["length"], 6))
  t0 = start_ns + ep["behaviour"] * int((max_steps * layout.dt + 1.0) * 1e9)
  for i, q in enumerate(ep["qpos"]):
    d.qpos[:] = q
    mujoco.mj_kinematics(mjm, d)
    quat = d.xquat[1]
    w, x, y, z = quat
    torso[i, :3] = d.xpos[1]
    torso[i, 3:] = (
      np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y)),
      np.arcsin(np.clip(2 * (w * y - z * x), -1, 1)),
      np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)),
    )
    ns = t0 + int(round(i * layout.dt * 1e9))
    stamp = {"sec": ns // 1_000_000_000, "nsec": ns % 1_000_000_000}
    transforms = [
      {
        "timestamp": stamp,
        "parent_frame_id": "world",
        "child_frame_id": mjm.body(b).name,
        "translation": dict(zip("xyz", map(float, d.xpos[b]))),
        "rotation": dict(zip("wxyz", map(float, d.xquat[b]))),
      }
      for b in range(1, mjm.nbody)
    ]
    log.write(FOXGLOVE_TOPIC, {"transforms": transforms}, log_time=ns)
  log.write(
    "/rollout",
    {
      "behaviour": ep["behaviour"] + 1,
      "return": ep["return"],
      "length": ep["length"],
      "class": ep["class"],
      "descriptors": ep["descriptors"],
      "dt": layout.dt,
      "torso": encode(torso),
      "joints": encode(ep["qpos"][:, layout.joint_qposadr]),
      "ctrl": encode(ep["ctrl"]),
    },
  )
  log.flush()
