"""Device selection: ``auto`` (CUDA when present), ``cpu``, ``cuda:N``, or ``per_job`` (GPU number
job mod GPU count, for sweeps whose jobs run in parallel, one per GPU; the CPU without CUDA)."""

from __future__ import annotations

import re

import warp as wp

# warpevo reports what it does itself; Warp's per-module load lines would drown it.
wp.config.log_level = wp.LOG_WARNING


def resolve(device: str, job: int = 0) -> str:
  """The Warp device name for a config value (``job``: the Hydra job number); ValueError naming the valid
  choices otherwise."""
  ncuda = wp.get_cuda_device_count()
  if device == "auto":
    return "cuda:0" if ncuda > 0 else "cpu"
  if device == "per_job":
    return f"cuda:{job % ncuda}" if ncuda > 0 else "cpu"
  if device == "cpu":
    return "cpu"
  m = re.fullmatch(r"cuda(?::(\d+))?", device)
  if m is None:
    raise ValueError(f"unknown device {device!r}; valid choices: auto, cpu, cuda:N, per_job")
  index = int(m.group(1) or 0)
  if index >= ncuda:
    raise ValueError(
      f"device {device!r} is not present ({ncuda} CUDA device(s)); valid choices: auto, cpu, per_job" + "".join(f", cuda:{i}" for i in range(ncuda))
    )
  return f"cuda:{index}"
