"""A clean stop on SIGTERM, SIGINT or SIGUSR2 (a scheduler's preemption, Ctrl-C, submitit's and SLURM's
warning before a time limit), in warpevo-train's process and in every launcher's job process (joblib's
workers, submitit's jobs), each of which installs it around its run.

The first signal only records itself: the training loop then lets the running generations finish,
checkpoints every replication and leaves the run unfinished for ``resume=RUN_DIR``, as ``wall_limit`` does,
so a stop loses nothing (a kill loses up to ``checkpoint_every`` generations). A second signal stops at once
(KeyboardInterrupt for SIGINT, exit 128 + signal for the others).
"""

from __future__ import annotations

import contextlib
import signal
import threading

SIGNALS = (signal.SIGTERM, signal.SIGINT, signal.SIGUSR2)


class Stop:
  """The signal received, if any, while ``handled`` is active."""

  def __init__(self) -> None:
    self.signum: int | None = None
    self._installed = False

  @property
  def name(self) -> str:
    return signal.Signals(self.signum).name if self.signum is not None else ""

  def _handler(self, signum: int, frame) -> None:
    if self.signum is None:
      self.signum = signum
      return
    if signum == signal.SIGINT:
      raise KeyboardInterrupt
    raise SystemExit(128 + signum)

  @contextlib.contextmanager
  def handled(self):
    """Within: SIGNALS are recorded (the first) or stop at once (the next); the handlers before (a
    launcher's) are restored after. Nested, or outside the main thread (where Python takes no handlers),
    it changes nothing."""
    if self._installed or threading.current_thread() is not threading.main_thread():
      yield self
      return
    previous = {s: signal.signal(s, self._handler) for s in SIGNALS}
    self._installed = True
    try:
      yield self
    finally:
      self._installed = False
      for s, h in previous.items():
        signal.signal(s, h)


STOP = Stop()  # the process's; warpevo-train's main and each job (warpevo.tools.train._app) install it
