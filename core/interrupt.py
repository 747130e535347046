"""Interruptions of a command-line run (SIGINT, SIGTERM, SIGHUP): recorded, so that nothing is published.

Blender calls Python from C (a render engine, an add-on's registration, a handler) and prints, then
swallows, any exception raised there: a Ctrl-C inside a Cycles render raised KeyboardInterrupt into Cycles'
own callback, the render returned what it had and the caller wrote it over the previous output, exit 0.
So an entry point calls `catch()`: each signal is recorded here and raised as `Interrupted` at once,
until the entry point says `blender_calls()` (before bpy is imported: importing it runs Python too);
from then on any frame may have Blender for its caller, so a signal is only recorded, and the render path
calls `check()` before and after each Blender render, the entry point before publishing.
A signal that was ignored when the process started (a background job of a non-interactive shell starts
with SIGINT ignored) stays ignored: whoever started the process chose that.
"""

from __future__ import annotations

import signal

SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
_received: list[int] = []
_at_once = True  # raise in the handler; False once Blender may be the caller


class Interrupted(BaseException):
    """A signal asked the run to stop; a BaseException, as KeyboardInterrupt, so no `except Exception` keeps it."""

    def __init__(self, signum: int, progress: str = ""):
        name = signal.Signals(signum).name
        super().__init__(f"{name} {progress}" if progress else name)  # "SIGINT after 3 of 10 cells"
        self.signum = signum
        self.exit_code = 128 + signum  # what a shell reports for a process the signal ended


def _record(signum, frame):
    _received.append(signum)
    if len(_received) == 1 and _at_once:  # a second one would cut the first one's cleanup short
        raise Interrupted(signum)


def catch() -> None:
    """Record SIGINT, SIGTERM and SIGHUP (those not ignored at start) from now on, in this process."""
    for sig in SIGNALS:
        if signal.getsignal(sig) is not signal.SIG_IGN:
            signal.signal(sig, _record)


def blender_calls() -> None:
    """From now on signals are only recorded: Blender may call any Python frame, and swallows what it raises."""
    global _at_once
    _at_once = False


def check() -> None:
    """Raise Interrupted if a signal was recorded."""
    if _received:
        raise Interrupted(_received[0])
