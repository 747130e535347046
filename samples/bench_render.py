"""Run time against error for every render path: the benchmark's command line (issue 9; method and
results in docs/bench.md). The code is the package samples/bench/ (bench/cli.py: the arguments and the
run); `python samples/bench_render.py --help` lists the arguments.
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import lab
from bench import cli

if __name__ == "__main__":
    sys.exit(cli.main(lab.arguments()))
