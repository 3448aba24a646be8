"""Evolution strategies (numpy), one module each, with ``ESState`` (what a checkpoint holds), ``ask`` and
``tell``; ``es.name`` picks one from ``ALGORITHMS``. Fitness is maximised throughout."""

from types import ModuleType

from . import openai

ALGORITHMS: dict[str, ModuleType] = {"openai": openai}
