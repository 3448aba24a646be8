"""Evolution strategies (numpy), one module each, with ``ESState`` (what a checkpoint holds), ``ask`` and
``tell``; ``es.name`` picks one from ``ALGORITHMS``. Fitness is maximised throughout."""

from types import ModuleType

from . import cmaes, openai, pgpe, snes

ALGORITHMS: dict[str, ModuleType] = {"openai": openai, "pgpe": pgpe, "snes": snes, "cmaes": cmaes}
