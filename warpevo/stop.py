"""A clean stop on SIGTERM or SIGINT (a scheduler's preemption, Ctrl-C).

The first signal only records itself: the training loop then lets the running generations finish,
checkpoints every replication and leaves the run unfinished for ``resume=RUN_DIR``, as ``wall_limit`` does,
so a stop loses nothing (a kill loses up to ``checkpoint_every`` generations). A second signal stops at once
(KeyboardInterrupt for SIGINT, exit 143 for SIGTERM).
"""

from __future__ import annotations

import contextlib
import signal

SIGNALS = (signal.SIGTERM, signal.SIGINT)


class Stop:
  """The signal received, if any, while ``handled`` is active."""

  def __init__(self) -> None:
    self.signum: int | None = None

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
    """Within: SIGTERM and SIGINT are recorded (the first) or stop at once (the next); restored after."""
    previous = {s: signal.signal(s, self._handler) for s in SIGNALS}
    try:
      yield self
    finally:
      for s, h in previous.items():
        signal.signal(s, h)


STOP = Stop()  # the process's; warpevo-train's main installs it around the runs
