"""``python -m warpevo`` is ``warpevo-train``."""

from .tools.train import main

main()
