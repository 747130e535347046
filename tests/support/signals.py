"""Children that the tests signal start with those signals at their default, whatever the launch: a
background job of a non-interactive shell starts with SIGINT (and SIGQUIT) ignored, nohup with SIGHUP
ignored, and a child inherits both. A test must set up what it relies on."""

import signal

SENT = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)  # the signals the tests send (SIGKILL cannot be ignored)


def at_default() -> None:
    """A subprocess preexec_fn: every signal of SENT at its default action."""
    for sig in SENT:
        signal.signal(sig, signal.SIG_DFL)
