"""One interrupt path: SIGINT (Ctrl-C) and SIGTERM become a clean stop.

Inside `handled()` either signal raises Interrupted, a BaseException (no `except
Exception` of a library swallows it), so every `finally` runs: temporary files are
removed and a folder output that was being written is dropped. Inside `deferred()` a
signal waits until the block ends: the few renames that put a finished output in place
are never cut in half. The command line prints one line and exits 128 + the signal's
number: 130 for SIGINT, 143 for SIGTERM.

A compiled kernel does not stop mid-call: the signal is acted on when it returns.
"""

import contextlib
import signal
import threading

SIGNALS = (signal.SIGINT, signal.SIGTERM)
_state = threading.local()


class Interrupted(BaseException):
    """The run was stopped by a signal; `status` is the exit status it calls for."""

    def __init__(self, signum):
        super().__init__(signal.Signals(signum).name)
        self.signum = signum
        self.status = 128 + signum


def _handler(signum, frame):
    if getattr(_state, "deferring", 0):
        _state.pending = signum
        return
    raise Interrupted(signum)


@contextlib.contextmanager
def handled():
    """SIGINT and SIGTERM raise Interrupted within (only the main thread may set
    signal handlers; elsewhere this does nothing)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {s: signal.signal(s, _handler) for s in SIGNALS}
    try:
        yield
    finally:
        for s, h in previous.items():
            signal.signal(s, h)


@contextlib.contextmanager
def deferred():
    """A signal that arrives within is raised when the block ends, not in its middle."""
    _state.deferring = getattr(_state, "deferring", 0) + 1
    try:
        yield
    finally:
        _state.deferring -= 1
        pending = getattr(_state, "pending", None)
        if pending is not None and not _state.deferring:
            _state.pending = None
            raise Interrupted(pending)
