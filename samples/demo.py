"""The main job: render every slide preset with the node path and the numpy reference, side by side.

    python samples/demo.py --out out [--size 512 256] [--preset NAME ...]

Writes, under OUT: renders/<preset>-<renderer>.exr (+ .json), <preset>.png (the pair and their
difference maps), and slides.png / slides.exr / slides.json: the whole deck on one sheet.
"""

from __future__ import annotations

import argparse
import datetime
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import lab

COMMAND = "make demo  (python samples/demo.py --out out)"


def arguments(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=Path("out"), help="output folder (default: out)")
    parser.add_argument("--size", nargs=2, type=int, default=(512, 256), metavar=("W", "H"))
    parser.add_argument("--preset", action="append", help="only these presets (default: all)")
    args = parser.parse_args(argv)
    if not all(1 <= v <= 8192 for v in args.size):
        parser.error(f"--size {args.size[0]} {args.size[1]}: width and height must be in [1, 8192]")
    return args


def figures(m: dict) -> list[str]:
    return [
        f"max {m['max_abs']:.2e}  rmse {m['rmse']:.2e}",
        f"psnr {m['psnr']:.1f} dB  >0.016: {m['over_threshold']:.2%}",
    ]


def main(argv) -> int:
    args = arguments(argv)
    pkg = lab.load()
    import bpy

    from illumination_lab.addon.renderers import render_nodes
    from illumination_lab.core import exr, metrics, presets, reference, sheet

    names = args.preset or list(presets.PRESETS)
    for name in names:
        try:
            presets.get(name)
        except KeyError as err:
            print(f"demo.py: error: {err.args[0]}", file=sys.stderr)
            return 2
    bpy.ops.wm.read_factory_settings(use_empty=True)
    pkg.register()
    renders = args.out / "renders"
    renders.mkdir(parents=True, exist_ok=True)
    rows, titles, record = [], [], {"command": COMMAND, "blender": bpy.app.version_string, "presets": {}}
    start = time.perf_counter()
    for i, name in enumerate(names, 1):
        preset = presets.get(name)
        nodes = render_nodes(preset.scene(tuple(args.size)))
        t0 = time.perf_counter()
        ref = reference.render(nodes.scene)
        ref_seconds = time.perf_counter() - t0
        p = nodes.passes
        on_passes = reference.shade_passes(
            nodes.scene, p["Position"].astype(float), p["Normal"].astype(float), p["index"]
        )
        away = metrics.away_from_edges(p["index"], reference.geometry(nodes.scene)["index"])
        m_ref, m_away = metrics.errors(nodes.rgba, ref), metrics.errors(nodes.rgba, ref, away)
        m_passes = metrics.errors(nodes.rgba, on_passes, nodes.rgba[..., 3] > 0)
        for renderer, rgba, seconds in (
            ("nodes", nodes.rgba, nodes.seconds["render"]),
            ("reference", ref, ref_seconds),
        ):
            exr.write(renders / f"{name}-{renderer}.exr", rgba)
            (renders / f"{name}-{renderer}.json").write_text(
                json.dumps({**nodes.scene.to_dict(), "preset": name, "renderer": renderer, "render_seconds": seconds})
            )
        label = f"{preset.slide} {preset.title}"
        row = [
            sheet.Cell([label, f"nodes (Cycles) {nodes.seconds['render']:.2f} s"], rgba=nodes.rgba),
            sheet.Cell([label, f"numpy reference {ref_seconds:.2f} s"], rgba=ref),
            sheet.Cell(
                ["|nodes - reference|", "tessellation + silhouettes"],
                diff=(nodes.rgba, ref),
                notes=[*figures(m_ref), f"max 1 px in from outlines {m_away['max_abs']:.2e}"],
            ),
            sheet.Cell(
                ["|nodes - reference on passes|", "node arithmetic alone"],
                diff=(nodes.rgba, on_passes),
                notes=figures(m_passes),
            ),
        ]
        display, linear = sheet.compose([row], f"{label}: {preset.summary}", [f"Blender {bpy.app.version_string}"])
        sheet.save(display, linear, args.out / f"{name}.png")
        rows.append(row)
        titles.append(preset.slide)
        record["presets"][name] = {
            "nodes_seconds": nodes.seconds,
            "reference_seconds": ref_seconds,
            "vs_reference": m_ref,
            "vs_reference_away_from_outlines": m_away,
            "vs_reference_on_passes": m_passes,
        }
        elapsed = time.perf_counter() - start
        print(
            f"[{i}/{len(names)}] {name}: nodes {nodes.seconds['render']:.2f} s, reference {ref_seconds:.2f} s, "
            f"max |nodes - passes| {m_passes['max_abs']:.1e}, ETA {elapsed / i * (len(names) - i):.0f} s",
            flush=True,
        )
    today = datetime.date.today().isoformat()
    footer = [
        f"PNG: renders through the sRGB transfer function; differences as the log heat map above. Blender "
        f"{bpy.app.version_string}, Cycles CPU, 1 sample at the pixel centre, {today}.",
        f"Rebuild: {COMMAND}",
    ]
    display, linear = sheet.compose(
        rows, "Illumination Lab: the slides' local model, node path vs numpy reference", footer, titles
    )
    sheet.save(display, linear, args.out / "slides.png", args.out / "slides.exr")
    (args.out / "slides.json").write_text(json.dumps(record, indent=1))
    print(f"slide sheet: {(args.out / 'slides.png').resolve()}")
    return 0


if __name__ == "__main__":
    argv = sys.argv[sys.argv.index("--") + 1 :] if "--" in sys.argv else sys.argv[1:]
    sys.exit(main(argv))
