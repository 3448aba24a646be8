"""Device selection: ``auto`` (CUDA when present), ``cpu`` or ``cuda:N``."""

from __future__ import annotations

import re

import warp as wp

# warpevo reports what it does itself; Warp's per-module load lines would drown it.
wp.config.log_level = wp.LOG_WARNING


def resolve(device: str) -> str:
  """The Warp device name for a config value; ValueError naming the valid choices otherwise."""
  ncuda = wp.get_cuda_device_count()
  if device == "auto":
    return "cuda:0" if ncuda > 0 else "cpu"
  if device == "cpu":
    return "cpu"
  m = re.fullmatch(r"cuda(?::(\d+))?", device)
  if m is None:
    raise ValueError(f"unknown device {device!r}; valid choices: auto, cpu, cuda:N")
  index = int(m.group(1) or 0)
  if index >= ncuda:
    raise ValueError(f"device {device!r} is not present ({ncuda} CUDA device(s)); valid choices: auto, cpu" + "".join(f", cuda:{i}" for i in range(ncuda)))
  return f"cuda:{index}"
