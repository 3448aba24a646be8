"""``python -m warpevo`` is ``warpevo-train``."""

from .train import main

main()
