"""The least time the deck's Cycles cells can take on this machine (docs/bench.md, "The deck's floor"):
each preset's cost of a sample per pixel, on one thread, with its spheres as Cycles' sphere primitive and
as their mesh (in alternation, the least of --rounds each), times the samples its cell took in a demo run.

    python samples/deck_floor.py --demo OUT [--spp 16] [--rounds 2] [--preset NAME ...]

OUT is a `make demo` (or `python samples/demo.py --out OUT [--size 512 256]`) folder: its slides.json
says the cells' size and the demo's time, its renders/<preset>-cycles*.json how many samples a pixel each
cell took. Prints a row per preset and the sum, which divided by the cores is the floor of the deck's
Cycles wall time (sampling is all but all of a cell's time: its sync, BVH and EXR write about 0.15 s a
render, samples/bench/profiling.py), beside the demo's own time.
"""

import argparse
import json
import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import lab

lab.load()
from illumination_lab.core import presets  # noqa: E402
from illumination_lab.renderers import cycles  # noqa: E402
from illumination_lab.renderers.registry import prepare_blender  # noqa: E402
from illumination_lab.sheets import cells  # noqa: E402

SPHERES = ("tessellated", "analytic")


class Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2, as every entry point does
        self.exit(2, f"deck_floor.py: error: {message}\n")


def cell_samples(demo: Path, preset: str) -> float | None:
    """The samples a pixel the demo's Cycles cell of `preset` took (both halves, every round), or None."""
    records = sorted((demo / "renders").glob(f"{preset}-cycles*.json"))
    return json.loads(records[0].read_text())["render"]["sampling"]["samples_mean"] if records else None


def main(argv: list[str]) -> int:
    parser = Parser(description=__doc__.splitlines()[0])
    parser.add_argument("--demo", type=Path, required=True)
    parser.add_argument("--spp", type=int, default=16)
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("--preset", action="append", help="default: every preset the demo rendered")
    args = parser.parse_args(argv)
    try:
        demo = json.loads((args.demo / "slides.json").read_text())
    except (OSError, ValueError) as err:
        parser.error(f"--demo {args.demo}: no demo's slides.json there ({cells.one_line(err)}): run the demo first")
    samples = {name: cell_samples(args.demo, name) for name in args.preset or presets.PRESETS}
    lacking = [name for name, n in samples.items() if n is None]
    if args.preset and lacking:
        parser.error(f"--preset {lacking[0]}: the demo in {args.demo} has no Cycles cell of it")
    samples = {name: n for name, n in samples.items() if n is not None}
    if not samples:
        parser.error(f"--demo {args.demo}: its sheet has no Cycles cells")
    names, size = list(samples), tuple(demo["resolution"])
    prepare_blender(threads=1)
    print("| preset | samples a pixel | s a sample: mesh, primitive | cell (s): mesh, primitive |")
    print("|---|---|---|---|")
    total = dict.fromkeys(SPHERES, 0.0)
    for name in names:
        desc = presets.get(name).scene(size)
        cost = {s: float("inf") for s in SPHERES}
        for _ in range(args.rounds):
            for s in SPHERES:
                seconds = cycles.render_cycles(desc, spp=args.spp, spheres=s).seconds["render"]
                cost[s] = min(cost[s], seconds / args.spp)
        cell = {s: cost[s] * samples[name] for s in SPHERES}
        total = {s: total[s] + cell[s] for s in SPHERES}
        costs, cell_times = (", ".join(f"{v[s]:.{d}f}" for s in SPHERES) for v, d in ((cost, 3), (cell, 1)))
        print(f"| `{name}` | {samples[name]:.0f} | {costs} | {cell_times} |")
    print(f"| all | | | {total['tessellated']:.0f}, {total['analytic']:.0f} |")
    cores = os.cpu_count() or 1
    print(
        f"one thread: {total['analytic']:.0f} s with primitives ({total['tessellated']:.0f} s with meshes); "
        f"the floor on this machine's {cores} cores: {total['analytic'] / cores:.0f} s of the deck's Cycles wall time"
    )
    t = demo["seconds"]
    cycles_time = sum(seconds for label, seconds in t["columns"].items() if label.startswith("cycles"))
    print(
        f"the demo ({size[0]} x {size[1]}, --jobs {demo['jobs']}): its Cycles cells {cycles_time:.0f} s summed over "
        f"its workers, the cells {t['cells']:.0f} s, {t['wall']:.0f} s in all"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main(lab.arguments()))
