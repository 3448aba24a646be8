"""What a run says — its header, progress, stops and summaries — goes to the terminal as printed lines, as
it always did, and, time-stamped, to its run directory's log file (``<hydra.job.name>.log``, the file Hydra's
job logging opens there) through Python's logging: also when ``quiet`` keeps the terminal silent, and also
for runs that share a process (``together=true``), each into its own directory's file."""

from __future__ import annotations

import logging
import os
import sys

LOG_NAME = "train"  # Hydra's job name for warpevo-train (its module's): the log file is train.log
FORMAT = "[%(asctime)s][%(levelname)s] - %(message)s"


class _File(logging.FileHandler):
  def handleError(self, record: logging.LogRecord) -> None:
    """A log file that cannot be written (a full disk) costs the terminal nothing: no traceback there."""


class RunMessages:
  """The messages of the run in ``run_dir``, each prefixed by ``label``: ``say`` logs and prints a line,
  ``log`` only logs it."""

  def __init__(self, run_dir: str, name: str = LOG_NAME, quiet: bool = False, label: str = ""):
    self.quiet, self.label = quiet, label
    self.logger = logging.getLogger(f"warpevo.run.{os.path.abspath(run_dir)}")
    self.logger.propagate = False  # the terminal gets the printed line only, not Hydra's console copy
    self.logger.setLevel(logging.INFO)
    for h in list(self.logger.handlers):  # an earlier run into this dir in this process that raised
      self.logger.removeHandler(h)
      h.close()
    self._handler = _File(os.path.join(run_dir, f"{name}.log"), delay=True)
    self._handler.setFormatter(logging.Formatter(FORMAT))
    self.logger.addHandler(self._handler)

  def log(self, line: str, error: bool = False) -> None:
    self.logger.log(logging.ERROR if error else logging.INFO, self.label + line)

  def say(self, line: str, error: bool = False) -> None:
    """Logs ``line`` and prints it: to stdout unless quiet, or, an ``error``, to stderr also when quiet."""
    self.log(line, error)
    if error or not self.quiet:
      print(self.label + line, file=sys.stderr if error else sys.stdout, flush=True)

  def close(self) -> None:
    self.logger.removeHandler(self._handler)
    self._handler.close()
