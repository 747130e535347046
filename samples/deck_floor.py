"""The least time the deck's Cycles cells can take on this machine (docs/bench.md, "The deck's floor"):
each preset's cost of a sample per pixel, on one thread, with its spheres as Cycles' sphere primitive and
as their mesh (in alternation, the least of --rounds each), times the samples its cell took in a demo run.

    python samples/deck_floor.py --demo OUT [--size 512 256] [--spp 16] [--rounds 2] [--preset NAME ...]

OUT is a `make demo` (or `python samples/demo.py --out OUT`) folder: its renders/<preset>-cycles*.json
say how many samples a pixel each cell took. Prints a row per preset and the sum, which divided by the
cores is the floor of the deck's Cycles wall time: sampling is all but all of a cell's time (its sync,
BVH and EXR write about 0.15 s a render, samples/bench/profiling.py).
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

SPHERES = ("tessellated", "analytic")


def cell_samples(demo: Path, preset: str) -> float:
    """The samples a pixel the demo's Cycles cell of `preset` took (both halves, every round)."""
    records = sorted((demo / "renders").glob(f"{preset}-cycles*.json"))
    if not records:
        raise SystemExit(f"deck_floor.py: no Cycles cell of {preset!r} in {demo / 'renders'}: run the demo first")
    return json.loads(records[0].read_text())["render"]["sampling"]["samples_mean"]


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--demo", type=Path, required=True)
    parser.add_argument("--size", type=int, nargs=2, default=(512, 256), metavar=("W", "H"))
    parser.add_argument("--spp", type=int, default=16)
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("--preset", action="append", help="default: every preset the demo rendered")
    args = parser.parse_args(argv)
    names = args.preset or [n for n in presets.PRESETS if list((args.demo / "renders").glob(f"{n}-cycles*.json"))]
    if not names:
        raise SystemExit(f"deck_floor.py: no Cycles cells in {args.demo / 'renders'}: run the demo first")
    samples = {name: cell_samples(args.demo, name) for name in names}
    prepare_blender(threads=1)
    print("| preset | samples a pixel | s a sample: mesh, primitive | cell (s): mesh, primitive |")
    print("|---|---|---|---|")
    total = dict.fromkeys(SPHERES, 0.0)
    for name in names:
        desc = presets.get(name).scene(tuple(args.size))
        cost = {s: float("inf") for s in SPHERES}
        for _ in range(args.rounds):
            for s in SPHERES:
                seconds = cycles.render_cycles(desc, spp=args.spp, spheres=s).seconds["render"]
                cost[s] = min(cost[s], seconds / args.spp)
        cell = {s: cost[s] * samples[name] for s in SPHERES}
        total = {s: total[s] + cell[s] for s in SPHERES}
        costs, cells = (", ".join(f"{v[s]:.{d}f}" for s in SPHERES) for v, d in ((cost, 3), (cell, 1)))
        print(f"| `{name}` | {samples[name]:.0f} | {costs} | {cells} |")
    print(f"| all | | | {total['tessellated']:.0f}, {total['analytic']:.0f} |")
    cores = os.cpu_count() or 1
    print(
        f"one thread: {total['analytic']:.0f} s with primitives ({total['tessellated']:.0f} s with meshes); "
        f"the floor on this machine's {cores} cores: {total['analytic'] / cores:.0f} s of the deck's Cycles wall time"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main(lab.arguments()))
