"""warpevo: neuroevolution of multi-behaviour robot controllers, batched in MuJoCo-Warp.

``warpevo.Policy``: a trained controller in numpy (``Policy.load(path)``, ``act(obs, behaviour)``), see
warpevo/policy.py.
"""

from importlib import metadata

try:
  __version__ = metadata.version("warpevo")
except metadata.PackageNotFoundError:  # a checkout that was not installed
  __version__ = "0+unknown"


def __getattr__(name: str):
  if name == "Policy":  # imported when asked for: ``import warpevo`` stays light for the commands
    from .policy import Policy

    return Policy
  raise AttributeError(f"module 'warpevo' has no attribute {name!r}")
