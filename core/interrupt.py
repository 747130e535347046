"""Interruptions of a command-line run (SIGINT, SIGTERM, SIGHUP): recorded, so that nothing is published,
and the run ended promptly.

Blender calls Python from C (a render engine, an add-on's registration, a handler) and prints, then
swallows, any exception raised there: a Ctrl-C inside a Cycles render raised KeyboardInterrupt into Cycles'
own callback, the render returned what it had and the caller wrote it over the previous output, exit 0.
So an entry point calls `catch()`: each signal is recorded here and raised as `Interrupted` at once,
until the entry point says `blender_calls()` (before bpy is imported: importing it runs Python too);
from then on any frame may have Blender for its caller, so a signal is only recorded, and the render path
calls `check()` before and after each Blender render, the entry point before publishing.

Inside a Blender render no Python runs at all, so a recorded signal would wait for the render's end (a
4096-sample Cycles render took 67 s to notice one). Each render therefore runs in `rendering(folder)`: a
thread woken by the signal itself (signal.set_wakeup_fd) gives the main thread GRACE to notice; if the
render is still going then, it removes the render's temporary folders, says the program's one line and ends
the process with 128 + the signal. Nothing is published from inside a render, so nothing half-written is
left; outside one, the main thread's own handler and `check()` stop the run as before.

A signal that was ignored when the process started (a background job of a non-interactive shell starts
with SIGINT ignored) stays ignored: whoever started the process chose that.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import threading
import time
from collections.abc import Callable
from pathlib import Path

SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
GRACE = 0.5  # s: where Python runs, the handler raises or check() comes within milliseconds
_received: list[int] = []
_at_once = True  # raise in the handler; False once Blender may be the caller
_rendering: list[Path] = []  # the temporary folders of the Blender render running now, if one is
_said = threading.Event()  # the program's one line is out: said once, by the main thread or the watch
_lock = threading.Lock()
_line: Callable[[str], str] = "interrupted by {}".format
_stderr = 2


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


def catch(line: Callable[[str], str] | None = None) -> None:
    """Record SIGINT, SIGTERM and SIGHUP (those not ignored at start) from now on, in this process.
    `line(what)` is the one line the program says when interrupted by `what` ("SIGINT", or with how far
    it got); `say` prints it."""
    global _line, _stderr
    if line is not None:
        _line = line
    caught = [sig for sig in SIGNALS if signal.getsignal(sig) is not signal.SIG_IGN]
    for sig in caught:
        signal.signal(sig, _record)
    if caught:
        _stderr = os.dup(2)  # the terminal's stderr, even while a render's output is captured
        read, write = os.pipe()
        os.set_blocking(write, False)
        signal.set_wakeup_fd(write, warn_on_full_buffer=False)
        threading.Thread(target=_watch, args=(read, {int(s) for s in caught}), daemon=True).start()


def blender_calls() -> None:
    """From now on signals are only recorded: Blender may call any Python frame, and swallows what it raises."""
    global _at_once
    _at_once = False


@contextlib.contextmanager
def deferred():
    """Signals only recorded within, and raised by check() where the caller chooses: for a loop waiting on
    locks that other threads share (a process pool's), where an exception raised mid-wait can leave one held."""
    global _at_once
    saved, _at_once = _at_once, False
    try:
        yield
    finally:
        _at_once = saved


def check() -> None:
    """Raise Interrupted if a signal was recorded."""
    if _received:
        raise Interrupted(_received[0])


def say(err: Interrupted) -> int:
    """The program's one line for `err`, unless it was said already; its exit code."""
    with _lock:
        if not _said.is_set():
            os.write(_stderr, (_line(str(err)) + "\n").encode())
            _said.set()
    return err.exit_code


@contextlib.contextmanager
def rendering(*folders: Path):
    """Around one Blender render whose files are all in `folders` (the render's own, and Blender's session
    folder, which its exit would remove): removed if the watch ends the process."""
    _rendering.extend(map(Path, folders))
    try:
        yield
    finally:
        del _rendering[-len(folders) :]


def _watch(fd: int, caught: set[int]) -> None:
    """The wake-up thread: for each signal caught, end the process if a render still holds it after GRACE."""
    while data := os.read(fd, 64):
        for signum in (s for s in data if s in caught):
            deadline = time.monotonic() + GRACE
            while _rendering and time.monotonic() < deadline:
                time.sleep(0.01)
            with _lock:
                if not _rendering or _said.is_set():
                    continue  # the render ended, or the main thread is ending the run: it says so
                for folder in _rendering:
                    shutil.rmtree(folder, ignore_errors=True)
                os.write(_stderr, (_line(signal.Signals(signum).name) + "\n").encode())
                os._exit(128 + signum)
