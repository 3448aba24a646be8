"""warpevo: neuroevolution of multi-behaviour robot controllers, batched in MuJoCo-Warp."""

from importlib import metadata

try:
  __version__ = metadata.version("warpevo")
except metadata.PackageNotFoundError:  # a checkout that was not installed
  __version__ = "0+unknown"
