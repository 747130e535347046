"""Running a command as a user whom file permissions bind, for the tests of unreadable and unwritable files."""

import os
import shutil
import subprocess
import sys

import pytest

NOBODY = ["setpriv", "--reuid=65534", "--regid=65534", "--clear-groups"]


def someone_else() -> list[str]:
    """A prefix that runs a command as a user a folder's permissions bind (they do not bind root); skips
    where there is none, or where this interpreter does not run as that user (its libraries root's alone)."""
    if os.geteuid() != 0:
        return []
    if shutil.which("setpriv") is None:
        pytest.skip("root, and no setpriv to run as another user: no permission binds root")
    done = subprocess.run([*NOBODY, sys.executable, "-c", ""], capture_output=True, text=True, timeout=60)
    if done.returncode != 0:
        line = (done.stderr.strip().splitlines() or ["no message"])[-1]
        pytest.skip(f"root, and {sys.executable} does not run as user 65534: {line}")
    return NOBODY
