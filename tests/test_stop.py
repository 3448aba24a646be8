"""warpevo.stop: the first SIGTERM/SIGINT is only recorded, the second stops at once, and the handlers
before are restored afterwards."""

import os
import signal

import pytest

from warpevo.stop import Stop


def _deliver(sig: int) -> None:
  os.kill(os.getpid(), sig)
  for _ in range(10_000):  # Python runs the handler at a bytecode boundary soon after
    pass


@pytest.mark.parametrize(("sig", "second"), [(signal.SIGTERM, SystemExit), (signal.SIGINT, KeyboardInterrupt)])
def test_first_signal_is_recorded_second_stops_at_once(sig, second):
  before = {s: signal.getsignal(s) for s in (signal.SIGTERM, signal.SIGINT)}
  stop = Stop()
  with stop.handled():
    _deliver(sig)
    assert stop.signum == sig and stop.name == signal.Signals(sig).name
    with pytest.raises(second) as e:
      _deliver(sig)
    if second is SystemExit:
      assert e.value.code == 128 + sig
  assert {s: signal.getsignal(s) for s in before} == before
  assert stop.signum == sig  # what was received stays known after
