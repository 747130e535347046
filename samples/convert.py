"""Convert materials between the slides' model, Blender 2.7x's hardness and the Principled BSDF, fitted in
image space (core/convert.py; docs/models.md, "Conversion"):

    python samples/convert.py material --kd 0.4 --ks 0.8 --n 20 [--ka 0.4] [--Od R,G,B] [--Os R,G,B]
    python samples/convert.py hardness 50 [--intensity 0.5]
    python samples/convert.py to-slides --base 0.8,0.45,0.2 --roughness 0.6 [--metallic 0] [--ior 1.5]
    python samples/convert.py blend FILE.blend --csv OUT.csv [--save-as NEW.blend] [--material NAME ...]
    python samples/convert.py chart --out docs/conversion.png
    python samples/convert.py pairs --out docs/phong-vs-principled.png

Each prints the closed form's and the fitted twin's parameters with their residuals (max, RMSE, FLIP).
`blend` converts every material of the file with a Principled BSDF or an Illumination Model node (or
those named) into a CSV, one row each; it needs Blender: the PyPI bpy, or
`blender -b FILE.blend --python samples/convert.py -- blend FILE.blend --csv OUT.csv`. The file itself is
never written: --save-as writes the file with each twin added to a new path. `chart` writes the PNG and
its CSV beside it (OUT.csv): hardness 1-511 to roughness. `pairs` draws the preset phong-vs-principled:
T4's spheres and their twins, the same with each pair swapped, and the difference at each place. Bad input:
one line on stderr, exit 2, nothing written.
"""

from __future__ import annotations

import argparse
import copy
import csv
import io
import os
import shlex
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import lab

PACKAGE = lab.load()
from illumination_lab.core import convert, exr, interrupt, metrics, presets, reference  # noqa: E402
from illumination_lab.core.scene import Material  # noqa: E402

COMMANDS = ("material", "hardness", "to-slides", "blend", "chart", "pairs")
CHART = tuple(int(h) for h in np.unique(np.round(np.geomspace(1, 511, 20))))  # log-spaced hardnesses


class Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2, as every entry point does
        self.exit(2, f"convert.py: error: {message}\n")


def t4():
    """The scene each conversion renders on: its centre sphere."""
    return presets.get(convert.SOURCE_PRESET).scene(convert.RESOLUTION)


def colour(text: str) -> tuple[float, float, float]:
    try:
        values = tuple(float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not three numbers R,G,B") from None
    if len(values) != 3 or not all(0.0 <= v <= 1.0 for v in values):
        raise argparse.ArgumentTypeError(f"{text!r} is not three numbers R,G,B in [0, 1]")
    return values


def arguments(argv: list[str]) -> argparse.Namespace:
    parser = Parser(description=__doc__.split("\n\n")[0])
    parser.add_argument("command", choices=COMMANDS)
    parser.add_argument("value", nargs="?", help="hardness: Blender 2.7x's hardness (1-511); blend: the file")
    parser.add_argument("--intensity", type=float, default=0.5, help="hardness: the specular intensity (0-2)")
    for key, default in (("ka", 0.4), ("kd", 0.4), ("ks", 0.8), ("n", 20.0)):
        parser.add_argument(f"--{key}", type=float, default=default, help=f"material: {key} (default {default})")
    parser.add_argument("--Od", type=colour, default=(1.0, 1.0, 1.0), help="material: O_d")
    parser.add_argument("--Os", type=colour, default=(1.0, 1.0, 1.0), help="material: O_s")
    parser.add_argument("--base", type=colour, default=(0.8, 0.8, 0.8), help="to-slides: Base Color")
    parser.add_argument("--roughness", type=float, default=0.5, help="to-slides: Roughness (0-1)")
    parser.add_argument("--metallic", type=float, default=0.0, help="to-slides: Metallic (0-1)")
    parser.add_argument("--ior", type=float, default=1.5, help=f"to-slides: IOR (1-{convert.IOR_MAX:g})")
    parser.add_argument("--csv", type=Path, help="blend: the report to write")
    parser.add_argument("--save-as", type=Path, help="blend: a NEW path for the file with the twins added")
    parser.add_argument("--material", action="append", help="blend: convert only this material (repeatable)")
    parser.add_argument("--out", type=Path, help="chart: the PNG to write (its CSV beside it); pairs: the PNG")
    args = parser.parse_args(argv)
    check(parser, args)
    return args


def _writable(parser, flag: str, path: Path, suffix: str) -> None:
    if path.suffix.lower() != suffix:
        parser.error(f"{flag} {path}: give a path ending in {suffix}")
    folder = path.resolve().parent
    if not folder.is_dir() or not os.access(folder, os.W_OK):
        parser.error(f"{flag} {path}: folder {folder} does not exist or takes no file")
    if path.is_dir():
        parser.error(f"{flag} {path}: is a folder")


def check(parser, args) -> None:
    """Every argument checked before any work: a bad one is one line and exit 2, nothing written."""
    if args.command == "hardness":
        try:
            convert.Legacy(int(args.value) if (args.value or "").isdigit() else args.value, args.intensity)
        except ValueError as err:
            parser.error(str(err))
    elif args.command == "material":
        if not all(0.0 <= v <= 1.0 for v in (args.ka, args.kd, args.ks)) or not 0.0 < args.n <= 1.0e6:
            parser.error("--ka, --kd, --ks must lie in [0, 1] and --n in (0, 1e6]")
    elif args.command == "to-slides":
        if not (0.0 <= args.roughness <= 1.0 and 0.0 <= args.metallic <= 1.0 and 1.0 <= args.ior <= convert.IOR_MAX):
            parser.error(f"--roughness, --metallic must lie in [0, 1] and --ior in [1, {convert.IOR_MAX:g}]")
    elif args.command == "blend":
        if args.value is None or args.csv is None:
            parser.error("blend needs the .blend file and --csv OUT.csv")
        source = Path(args.value)
        if not source.is_file() or not os.access(source, os.R_OK):
            parser.error(f"{source}: no readable file there")
        with open(source, "rb") as f:
            magic = f.read(7)
        if magic != b"BLENDER" and magic[:2] not in (b"\x1f\x8b", b"\x28\xb5"):  # plain, gzip or zstd
            parser.error(f"{source}: not a .blend file")
        _writable(parser, "--csv", args.csv, ".csv")
        if args.save_as is not None:
            _writable(parser, "--save-as", args.save_as, ".blend")
            if args.save_as.exists():  # the source among them: it is never written
                parser.error(f"--save-as {args.save_as}: exists; give a new path")
    elif args.command in ("chart", "pairs"):
        if args.out is None:
            parser.error(f"{args.command} needs --out OUT.png")
        _writable(parser, "--out", args.out, ".png")


def _params(d: dict) -> str:
    def show(v):
        return "(" + ", ".join(f"{x:.3f}" for x in v) + ")" if isinstance(v, tuple) else f"{v:.4g}"

    return ", ".join(f"{k} {show(v)}" for k, v in d.items())


def report(title: str, c: convert.Conversion) -> str:
    lines = [f"{title}: {_params(c.source)}"]
    for name, r in (("closed form", c.closed), ("fitted", c.fitted)):
        lines.append(f"  {name:11s} {_params(r.params)}")
        lines.append(f"  {'':11s} max {r.max_abs:.4f}  RMSE {r.rmse:.4f}  FLIP {r.flip:.4f}")
    return "\n".join(lines)


def csv_text(rows: list[dict], columns) -> str:
    text = io.StringIO()
    writer = csv.DictWriter(text, fieldnames=list(columns), lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    return text.getvalue()


def write_csv(path: Path, rows: list[dict], columns) -> None:
    text = csv_text(rows, columns)
    exr.replace_atomically(path, lambda tmp: tmp.write_text(text))


def blend(args) -> int:
    interrupt.blender_calls()  # from here a signal is recorded, and checked before anything is written
    import bpy

    from illumination_lab.addon import convert_blend

    source = str(Path(args.value).resolve())
    if bpy.data.filepath != source:  # the PyPI bpy; inside Blender the file given to -b is open already
        bpy.ops.wm.open_mainfile(filepath=source, load_ui=False)
    try:
        rows = convert_blend.convert_file(args.material, twins=args.save_as is not None)
    except ValueError as err:
        Parser().error(f"{args.value}: {err}")
    interrupt.check()
    if args.save_as is not None:
        target = args.save_as.resolve()
        exr.replace_atomically(target, lambda tmp: bpy.ops.wm.save_as_mainfile(filepath=str(tmp), copy=True))
    write_csv(args.csv, rows, convert_blend.COLUMNS)
    for r in rows:
        print(f"{r['material']} ({r['direction']}): RMSE closed {r['closed_rmse']:.4f}, fitted {r['fitted_rmse']:.4f}")
    print(f"{len(rows)} materials -> {args.csv}" + (f", twins in {args.save_as}" if args.save_as else ""))
    return 0


def chart(args) -> int:
    """Hardness 1-511 (intensity 0.5) to roughness: the closed form and the fit, each with its residual."""
    rows = []
    for h in CHART:
        c = convert.to_principled(convert.Legacy(h), t4())
        rows.append(
            {
                "hardness": h,
                "closed_roughness": c.closed.params["roughness"],
                "closed_rmse": c.closed.rmse,
                "closed_max": c.closed.max_abs,
                "closed_flip": c.closed.flip,
                "fitted_roughness": c.fitted.params["roughness"],
                "fitted_ior": c.fitted.params["eta"],
                "fitted_base": c.fitted.params["base_color"][0],
                "fitted_rmse": c.fitted.rmse,
                "fitted_max": c.fitted.max_abs,
                "fitted_flip": c.fitted.flip,
            }
        )
    fig = figure(rows, shlex.join(["python", "samples/convert.py", "chart", "--out", str(args.out)]))
    interrupt.check()

    def save(tmp):
        fig.savefig(tmp, dpi=110, format="png")

    exr.commit_pair(args.out, save, args.out.with_suffix(".csv"), csv_text(rows, rows[0].keys()))
    for r in rows:
        print(
            f"h {r['hardness']:3d}: roughness closed {r['closed_roughness']:.3f} (RMSE {r['closed_rmse']:.4f}),"
            f" fitted {r['fitted_roughness']:.3f} (RMSE {r['fitted_rmse']:.4f})"
        )
    return 0


def figure(rows: list[dict], command: str):
    """The chart as a matplotlib figure."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    h = [r["hardness"] for r in rows]
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(7.0, 6.0), sharex=True, constrained_layout=True)
    top.plot(h, [r["closed_roughness"] for r in rows], "o-", label="closed form: r = (2 / (h + 2))^(1/4)")
    top.plot(h, [r["fitted_roughness"] for r in rows], "s-", label="fitted in image space")
    top.set_ylabel("Principled Roughness")
    top.set_title("Blender 2.7x CookTorr hardness (intensity 0.5) to the Principled BSDF")
    top.legend()
    for key, style in (("rmse", "-"), ("max", ":"), ("flip", "--")):
        bottom.plot(h, [r[f"closed_{key}"] for r in rows], "o" + style, color="C0", label=f"closed {key}")
        bottom.plot(h, [r[f"fitted_{key}"] for r in rows], "s" + style, color="C1", label=f"fitted {key}")
    bottom.set_xscale("log")
    bottom.set_yscale("log")
    bottom.set_xlabel("hardness h")
    bottom.set_ylabel("residual")
    bottom.legend(ncol=3, fontsize=8)
    fig.text(0.01, 0.005, command, fontsize=7, family="monospace")
    return fig


PAIRS = ("phong-vs-principled", (576, 96))  # the preset and its size: six spheres in a row


def pairs(args) -> int:
    """The preset, again with each Phong sphere and its twin swapped, and |difference| (the heat map of the
    sheets): each twin seen at its source's place, which is not the centre sphere it was fitted on."""
    from illumination_lab.sheets import layout

    desc = presets.get(PAIRS[0]).scene(PAIRS[1])
    swapped = copy.deepcopy(desc)
    keys = [o.material for o in desc.objects]
    for a, b in zip(keys[::2], keys[1::2], strict=True):
        swapped.materials[a], swapped.materials[b] = desc.materials[b], desc.materials[a]
    first, second = reference.render(desc), reference.render(swapped)
    index = reference.geometry(desc)["index"]
    figures = [metrics.errors(first, second, index == k) for k in range(len(keys))]
    d, _ = layout.difference(first, second)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    line = "; ".join(
        f"{desc.objects[k].name}: RMSE {figures[k]['rmse']:.4f}, max {figures[k]['max_abs']:.3f}"
        for k in range(0, len(keys), 2)
    )
    fig, rows = plt.subplots(3, 1, figsize=(7.0, 4.4), constrained_layout=True)
    titles = (
        "phong-vs-principled: T4's Phong spheres, each followed by its fitted Principled twin",
        "each pair swapped: the twin at its source's place",
        f"|difference| (the sheets' log heat map) at each place\n{line}",
    )
    for ax, image, title in zip(
        rows, (layout.srgb(first[..., :3]), layout.srgb(second[..., :3]), layout.heat(d.max(-1))), titles, strict=True
    ):
        ax.imshow(image)
        ax.set_title(title, fontsize=7)
        ax.set_axis_off()
    command = shlex.join(["python", "samples/convert.py", "pairs", "--out", str(args.out)])
    fig.text(0.01, 0.005, command, fontsize=7, family="monospace")
    exr.replace_atomically(args.out, lambda tmp: fig.savefig(tmp, dpi=110, format="png"))
    plt.close(fig)
    print(line)
    return 0


def main(argv: list[str]) -> int:
    interrupt.catch("convert.py: interrupted by {}: nothing written".format)
    try:
        return command(arguments(argv))
    except interrupt.Interrupted as err:
        return interrupt.say(err)


def command(args) -> int:
    if args.command == "pairs":
        return pairs(args)
    if args.command == "blend":
        return blend(args)
    if args.command == "chart":
        return chart(args)
    if args.command == "hardness":
        src = convert.Legacy(int(args.value), args.intensity)
        print(report("Blender 2.7x hardness -> Principled", convert.to_principled(src, t4())))
    elif args.command == "material":
        m = Material(ka=args.ka, kd=args.kd, ks=args.ks, n=args.n, Od=args.Od, Os=args.Os)
        print(report("slides' Phong -> Principled", convert.to_principled(m, t4())))
    else:
        m = Material(
            ka=0.0,
            kd=0.0,
            ks=1.0,
            Od=args.base,
            Os=args.base,
            specular=convert.PRINCIPLED,
            roughness=args.roughness,
            metallic=args.metallic,
            eta=args.ior,
            diffuse_roughness=0.0,
        )
        print(report("Principled -> slides' Phong", convert.to_slides(m, t4())))
    return 0


if __name__ == "__main__":
    sys.exit(main(lab.arguments()))
