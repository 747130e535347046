"""A pool whose one worker is killed while it sends its result (tests/test_sheet_concurrency.py): as soon as
the first bytes of a large result reach the pool's result pipe, this process raises inside
executors.processes, so the kill lands inside the result's transfer. Prints "shut down" once the pool is."""

import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "samples"))
import lab  # at the top: a spawn worker runs this module as its __mp_main__

lab.load()
from illumination_lab.sheets import executors  # noqa: E402

MEGABYTES = 400  # its transfer takes far longer than this process takes to see its start and raise


def large_result() -> bytes:
    return bytes(MEGABYTES << 20)


if __name__ == "__main__":
    try:
        with executors.processes(1) as pool:
            pool.submit(large_result)
            while not pool._result_queue._reader.poll(0.001):  # the transfer has begun
                time.sleep(0.0)
            raise KeyboardInterrupt
    except KeyboardInterrupt:
        print("shut down", flush=True)
