"""warpevo.stop: the first SIGTERM/SIGINT/SIGUSR2 is only recorded, the second stops at once, and the
handlers before are restored afterwards; nested, or off the main thread, it changes nothing."""

import os
import signal
import threading

import pytest

from warpevo.stop import Stop


def _deliver(sig: int) -> None:
  os.kill(os.getpid(), sig)
  for _ in range(10_000):  # Python runs the handler at a bytecode boundary soon after
    pass


@pytest.mark.parametrize(("sig", "second"), [(signal.SIGTERM, SystemExit), (signal.SIGINT, KeyboardInterrupt), (signal.SIGUSR2, SystemExit)])
def test_first_signal_is_recorded_second_stops_at_once(sig, second):
  before = {s: signal.getsignal(s) for s in (signal.SIGTERM, signal.SIGINT, signal.SIGUSR2)}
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


def test_nested_or_off_the_main_thread_it_installs_nothing():
  stop, seen = Stop(), []
  with stop.handled():
    mine = signal.getsignal(signal.SIGTERM)
    with stop.handled():
      assert signal.getsignal(signal.SIGTERM) == mine
    assert signal.getsignal(signal.SIGTERM) == mine  # the inner exit restored nothing
  before = signal.getsignal(signal.SIGTERM)

  def worker():
    with stop.handled():
      seen.append(signal.getsignal(signal.SIGTERM))

  t = threading.Thread(target=worker)
  t.start()
  t.join()
  assert seen == [before]
