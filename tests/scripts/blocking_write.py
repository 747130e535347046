"""Run samples/render.py with its EXR and JSON commit stopped at one step, for a test to kill it there.

    python tests/scripts/blocking_write.py MARKER STEP samples/render.py ARGS...

STEP is "exr-written" (the EXR's temporary is complete, nothing renamed yet) or "exr-renamed" (the EXR is
in place, its JSON not yet). There the child creates MARKER and waits until it is killed, so the test
kills it inside the write, deterministically, rather than after a guessed sleep.
"""

import os
import runpy
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "samples"))
import lab

lab.load()
from illumination_lab.core import exr  # noqa: E402

marker, step, script, *args = sys.argv[1:]


def stop_here() -> None:
    Path(marker).write_text(str(os.getpid()))
    while True:  # Python runs signal handlers between sleeps: SIGINT and SIGTERM land here
        time.sleep(0.05)


if step == "exr-written":
    write_exr = exr.write_exr

    def written(path, *a, **k):
        write_exr(path, *a, **k)
        stop_here()

    exr.write_exr = written
elif step == "exr-renamed":
    replace = os.replace

    def renamed(src, dst, *a, **k):
        replace(src, dst, *a, **k)
        if str(dst).endswith(".exr"):
            stop_here()

    os.replace = renamed
else:
    sys.exit(f"blocking_write.py: unknown step {step!r}")
sys.argv = [script, *args]
runpy.run_path(script, run_name="__main__")
