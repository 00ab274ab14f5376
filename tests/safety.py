"""A hang guard for the tests of files from strangers (the loopback listener is a fixture in
conftest.py)."""

import contextlib
import signal


@contextlib.contextmanager
def no_hang(seconds: int = 20):
    """Fail instead of hanging; not a speed assertion."""

    def alarm(*_):
        raise TimeoutError("the ASM reader hung")

    previous = signal.signal(signal.SIGALRM, alarm)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
