"""A stop request from a signal, acted on at a safe point. The CLI's SIGINT and SIGTERM handlers
only set it; the runner checks it once a step and raises KeyboardInterrupt there, so the cleanup
(stop the firmware, close the logs) is never cut short. Measured: a handler that raised at once
hit the cleanup itself half the time (a SIGTERM that interrupted LCM's select raised again
inside it) and left glider_fw running."""
from __future__ import annotations

import signal

_requested: list[str] = []


def request(signum, _frame=None) -> None:
    _requested.append(signal.Signals(signum).name)


def install() -> None:
    """SIGINT and SIGTERM request a stop (main thread only)."""
    signal.signal(signal.SIGINT, request)
    signal.signal(signal.SIGTERM, request)


def check() -> None:
    """Raises KeyboardInterrupt(signal name) if a stop was requested."""
    if _requested:
        raise KeyboardInterrupt(_requested[0])
