"""warpevo: neuroevolution of multi-behaviour robot controllers, batched in MuJoCo-Warp.

``warpevo.train(overrides, out_dir)``: one run, as warpevo-train does it (warpevo/job.py);
``warpevo.Policy``: a trained controller in numpy (``Policy.load(path)``, ``act(obs, behaviour)``), see
warpevo/policy.py.
"""

from importlib import metadata

try:
  __version__ = metadata.version("warpevo")
except metadata.PackageNotFoundError:  # a checkout that was not installed
  __version__ = "0+unknown"


def __getattr__(name: str):
  """``warpevo.Policy`` and ``warpevo.train``, imported when asked for: ``import warpevo`` stays light."""
  if name == "Policy":
    from .policy import Policy

    return Policy
  if name == "train":
    from .job import train

    return train
  raise AttributeError(f"module 'warpevo' has no attribute {name!r}")
