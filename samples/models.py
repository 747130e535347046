"""Why models differ, as pictures: lobe plots, the lobe objects in a render, the energy audit, the
parameter translation and the BRDF slices (issues 16, 23; docs/models.md shows each).

    python samples/models.py lobes [--preset model-ladder] [--over view|light] --out docs/lobes.png
    python samples/models.py lobe-mesh [--preset model-ladder] --out docs/lobe-mesh.png
    python samples/models.py energy [--spp 256] [--size 96] [--no-cycles] --out docs/energy.png
    python samples/models.py translate --out docs/translate.png
    python samples/models.py slices [--models phong,ggx] [--phi-d 90] [--size 180] --out docs/slices.png

Each writes the PNG and a JSON of its numbers beside it (OUT.json), and prints a summary. `lobe-mesh` and
`energy` (unless --no-cycles) need Blender: the PyPI bpy, or `blender -b -P samples/models.py -- ...`.
matplotlib draws every picture; without it `slices` is refused (the models sheet's slices need none).
Bad arguments: one line on stderr, exit code 2, nothing written.
"""

from __future__ import annotations

import argparse
import atexit
import itertools
import json
import math
import shlex
import sys
import textwrap
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import lab

PACKAGE = lab.load()
from illumination_lab.core import (  # noqa: E402
    energy,
    exr,
    fitting,
    lobes,
    presets,
    reference,
    reflection,
    slices,
)
from illumination_lab.core.lobes import Lobe, matched_params  # noqa: E402
from illumination_lab.core.reflection import MODELS  # noqa: E402
from illumination_lab.core.scene import Material  # noqa: E402
from illumination_lab.sheets import plans  # noqa: E402

COMMANDS = ("lobes", "lobe-mesh", "energy", "translate", "slices")


class Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2, as every entry point does
        self.exit(2, f"models.py: error: {message}\n")


def arguments(argv: list[str]) -> argparse.Namespace:
    parser = Parser(description=__doc__.split("\n\n")[0])
    parser.add_argument("picture", choices=COMMANDS)
    parser.add_argument("--preset", default="model-ladder", help="lobes, lobe-mesh: the scene (default model-ladder)")
    parser.add_argument("--over", choices=lobes.OVER, default="view", help="lobes: sweep the viewer or the light")
    parser.add_argument("--spp", type=int, default=256, help="energy: Cycles samples per render (two renders)")
    parser.add_argument("--size", type=int, default=96, help="energy, slices: each image's side in pixels")
    parser.add_argument("--models", help="slices: the models, comma-separated (default: the ladder's)")
    parser.add_argument("--phi-d", type=float, default=90.0, help="slices: phi_d in degrees (default 90)")
    parser.add_argument("--no-cycles", action="store_true", help="energy: the numpy furnace only (no bpy)")
    parser.add_argument("--out", type=Path, required=True, help="the PNG to write")
    args = parser.parse_args(argv)
    if args.out.suffix.lower() != ".png":
        parser.error(f"--out {args.out}: give a path ending in .png")
    if not args.out.resolve().parent.is_dir():
        parser.error(f"--out {args.out}: folder {args.out.resolve().parent} does not exist")
    if args.preset not in presets.PRESETS:
        parser.error(f"unknown preset {args.preset!r}; known: {', '.join(presets.PRESETS)}")
    if not 1 <= args.spp <= 1 << 16 or not 8 <= args.size <= 1024:
        parser.error(f"--spp {args.spp} / --size {args.size}: spp in [1, 65536], size in [8, 1024]")
    args.models = [m.strip() for m in args.models.split(",")] if args.models else list(reflection.ladder())
    unknown = [m for m in args.models if m not in MODELS]
    if unknown:
        parser.error(f"--models: unknown reflection models {unknown}; known: {', '.join(MODELS)}")
    if not 0.0 <= args.phi_d <= 360.0:
        parser.error(f"--phi-d {args.phi_d:g}: give degrees in [0, 360]")
    if args.picture == "slices" and lobes.can_plot():
        parser.error(f"slices: {lobes.can_plot()} (the models sheet's slice row needs none)")
    return args


def command(argv: list[str]) -> str:
    return shlex.join(["python", "samples/models.py", *argv])


def save_json(path: Path, record: dict) -> None:
    text = json.dumps(record, indent=1) + "\n"
    exr.replace_atomically(path.with_suffix(".json"), lambda tmp: tmp.write_text(text))


def blender() -> None:
    """Register the add-on in an empty file (the PyPI bpy or Blender's own Python)."""
    import bpy

    bpy.ops.wm.read_factory_settings(use_empty=True)
    PACKAGE.register()
    atexit.register(PACKAGE.unregister)  # bpy 4.2 crashes at exit while an add-on's classes are registered


# -- lobes ------------------------------------------------------------------------------------------------


def ladder_lobes(desc) -> list[Lobe]:
    """Each sphere's own specular lobe (k_s its weight), as the preset gives it; where spheres share a model
    (the toon-glossy preset's sizes), each lobe is named by its sphere, so that each keeps its own curve."""
    spheres = [(ob.name, desc.materials[ob.material]) for ob in desc.objects]
    shared = len({m.specular for _, m in spheres}) < len(spheres)
    return [
        Lobe(m.specular, dict(m.params), m.ks, f"{MODELS[m.specular].title}, {name}" if shared else "")
        for name, m in spheres
    ]


def picture_lobes(args, argv) -> dict:
    desc = presets.get(args.preset).scene(presets.DEFAULT_RESOLUTION)
    middle = len(desc.objects) // 2
    N, L, V = plans.highlight(desc, middle)
    drawn = ladder_lobes(desc)
    title = f"{args.preset}: each sphere's specular lobe at {desc.objects[middle].name}'s highlight"
    fig = lobes.figure(drawn, N, L, V, args.over, title, (1500, 520))
    fig.text(0.01, 0.005, f"Rebuild: {command(argv)}", fontsize=7, color="0.4")
    lobes.save(fig, args.out)
    p = lobes.polar(drawn, N, L, V, args.over)
    peaks = {t: {"peak": float(v.max()), "at_degrees": math.degrees(p.angles[v.argmax()])} for t, v in p.values.items()}
    return {"N": N, "L": L, "V": V, "over": args.over, "lobes": peaks, "at_V": p.at_free}


def picture_lobe_mesh(args, argv) -> dict:
    """Each sphere's own lobe as an object at its highlight (for the slides' front view), one scale for all,
    rendered by the node path in place from a raised camera at the side, so the lobes show in 3D."""
    blender()
    import bpy
    from matplotlib.figure import Figure

    from illumination_lab.addon import build
    from illumination_lab.addon.lobe_mesh import add_lobes
    from illumination_lab.renderers.passes import configure_emission_path, render_passes
    from illumination_lab.sheets import layout

    size = (1280, 640)
    front = presets.get(args.preset).scene(size)
    points = [plans.highlight(front, k) for k in range(len(front.objects))]
    drawn = ladder_lobes(front)
    peaks = [
        float(lobes.hemisphere([lobe], *nlv)[4][lobe.title].max()) for lobe, nlv in zip(drawn, points, strict=True)
    ]
    scale = 2.0 / max(peaks)  # the tallest lobe 2 units long
    side = presets.get(args.preset).scene(size)
    spread = side.objects[-1].center[0] - side.objects[0].center[0]
    side.camera = presets.look_at((0.6 * spread, -1.45 * spread, 0.8 * spread), (0.9, -0.6, 0.0), size)
    scene = build.lab_scene()
    build.build_scene(side, scene)
    made = []
    for ob, lobe, (N, L, V) in zip(front.objects, drawn, points, strict=True):
        P = np.asarray(ob.center) + ob.radius * np.asarray(N)
        made += add_lobes(scene, [lobe], P, N, L, V, "view", scale=scale)
    configure_emission_path(scene)
    passes, seconds = render_passes(scene)
    rgba = passes["rgba"].astype(float)
    image = layout.srgb(rgba[..., :3]) * rgba[..., 3:] + layout.BACKGROUND * (1.0 - rgba[..., 3:])
    fig = Figure(figsize=(size[0] / 100, size[1] / 100 + 1.1), dpi=100)
    ax = fig.add_axes((0.0, 1.1 / (size[1] / 100 + 1.1), 1.0, 1.0 - 1.1 / (size[1] / 100 + 1.1)))
    ax.imshow(image)
    ax.set_axis_off()
    names = ", ".join(MODELS[lobe.model].title for lobe in drawn)
    caption = (
        f"{args.preset} by the node path in place ({seconds:.2f} s), seen from a raised camera at the side. Each "
        "sphere's specular lobe k_s π f (N·L) is a mesh object (addon/lobe_mesh.py) at its highlight for the slides' "
        f"front view (the light held, the viewer swept), one scale for all ({scale:.3f} units per unit), each in its "
        f"model's colour, left to right: {names}."
    )
    fig.text(0.01, 0.135, "\n".join(textwrap.wrap(caption, 190)), fontsize=9, va="top")
    fig.text(0.01, 0.03, f"Rebuild: {command(argv)}  (Blender {bpy.app.version_string})", fontsize=8, color="0.4")
    lobes.save(fig, args.out)
    return {
        "objects": [o.name for o in made],
        "scale": scale,
        "blender": bpy.app.version_string,
        "render_seconds": seconds,
        "peaks": dict(zip([ob.name for ob in front.objects], peaks, strict=True)),
    }


# -- energy ----------------------------------------------------------------------------------------------

THETAS = np.radians(np.linspace(0.0, 89.0, 46))
SHOWN = {name: m.showcase for name, m in MODELS.items() if m.showcase is not None}  # what each model shows


def families() -> dict[str, list[str]]:
    """The albedo panels: each family's models, the specular models' families first, in registry order."""
    panels: dict[str, list[str]] = {}
    for name in sorted(SHOWN, key=lambda name: MODELS[name].term != "specular"):
        panels.setdefault(SHOWN[name].family, []).append(name)
    return panels


def short(model: str) -> str:
    return MODELS[model].width.header if MODELS[model].width else MODELS[model].title


def furnace_spheres() -> list[tuple[str, dict]]:
    """One sphere per model, its term at k = 1; then the sums past 1 of T6's k_d 0.8 + k_s 0.7 under the
    slides' diffuse, a BRDF's first, then the slides' model's."""
    term_at_one = {"diffuse": {"kd": 1.0, "ks": 0.0}, "specular": {"kd": 0.0, "ks": 1.0}}
    spheres = [
        (name, {**term_at_one[MODELS[name].term], MODELS[name].term: name, **shown.furnace})
        for name, shown in SHOWN.items()
        if shown.furnace is not None
    ]
    sums = sorted((name for name, shown in SHOWN.items() if shown.t6 is not None), key=lambda n: not MODELS[n].bounded)
    return spheres + [
        (f"T6 k_d 0.8 + k_s 0.7, {short(name)}", {"kd": 0.8, "ks": 0.7, MODELS[name].term: name, **SHOWN[name].t6})
        for name in sums
    ]


OVER = 1.01  # pbrt's energy test: a furnace value past it gains energy (noise and quadrature stay far below)
CAUSE_COLOURS = {"model": (0.85, 0.1, 0.1), "light": (1.0, 0.6, 0.0), "sum": (0.55, 0.25, 0.75)}


def label(model: str, values: dict) -> str:
    return ", ".join([MODELS[model].title, *(f"{key} {value:g}" for key, value in values.items())])


def albedo_panels(fig, grid, record: dict) -> float:
    """The directional albedo curves, one panel per family; returns the largest stated error."""
    worst = 0.0
    for k, (title, models) in enumerate(families().items()):
        ax = fig.add_subplot(grid[0, 6 * k : 6 * k + 5])
        for model in models:
            for j, values in enumerate(SHOWN[model].albedo):
                params = {p.key: p.default for p in MODELS[model].params}
                params |= {"f0": 1.0} if "f0" in params else {}
                params |= values
                a, error = energy.albedo_curve(MODELS[model], params, THETAS)
                worst = max(worst, float(error.max()))
                style = ("-", "--", ":")[j % 3]
                ax.plot(
                    np.degrees(THETAS),
                    a,
                    color=lobes.colour_of(model),
                    lw=1.3,
                    ls=style,
                    label=label(model, values),
                )
                record["albedo"].append(
                    {
                        "model": model,
                        "params": params,
                        "theta_degrees": np.degrees(THETAS).tolist(),
                        "albedo": a.tolist(),
                        "error": error.tolist(),
                    }
                )
        ax.axhline(1.0, color="0.3", lw=0.8)
        ax.axhline(OVER, color="0.6", lw=0.6, ls=":")
        ax.set_title(f"{title}: directional albedo", fontsize=10)
        ax.set_xlabel("view angle θ_o (degrees)", fontsize=8)
        ax.legend(fontsize=6.5, frameon=False, loc="best")
        ax.tick_params(labelsize=7)
    return worst


def furnace_panels(fig, grid, args, record: dict) -> float:
    """Each material's white furnace, numpy and (unless --no-cycles) Cycles; returns the largest noise."""
    from matplotlib.colors import TwoSlopeNorm

    norm, noise, axes = TwoSlopeNorm(vmin=0.0, vcenter=1.0, vmax=1.6), 0.0, []
    if not args.no_cycles:
        from illumination_lab.renderers import furnace
    for k, (name, values) in enumerate(furnace_spheres()):
        m = Material(ka=0.0, **values)
        desc = energy.furnace_scene(m, (args.size, args.size))
        image, error = energy.furnace(desc)
        covered, c = image[..., 3] > 0, args.size // 2
        images = [("numpy, the model", image, OVER + error)]  # past 1.01 by more than its own error
        entry = {
            "name": name,
            "material": m.to_dict(),
            "numpy_error": error,
            "numpy_centre": float(image[c, c, :3].mean()),
            "numpy_past_1.01": float((image[..., :3].max(-1) > OVER)[covered].mean()),
        }
        if not args.no_cycles:
            result = furnace.white_furnace(desc, args.spp)
            alpha = result.rgba[..., 3:4]
            cycles = result.rgba.copy()
            cycles[..., :3] = np.where(alpha > 0, result.rgba[..., :3] / np.maximum(alpha, 1e-9), 0.0)
            full = (alpha[..., 0] == 1.0) & covered
            images.append(("Cycles, its counterpart", cycles, OVER + 4.0 * result.settings["noise_rms"]))
            noise = max(noise, result.settings["noise_rms"])
            entry |= {
                "cycles_centre": float(cycles[c, c, :3].mean()),
                "cycles_noise_rms": result.settings["noise_rms"],
                "mean_difference": float((cycles[..., :3] - image[..., :3])[full].mean()),
            }
        record["furnace"].append(entry)
        row, col = 1 + k // (grid.ncols // 6), 6 * (k % (grid.ncols // 6))
        for j, (what, picture, past) in enumerate(images):
            ax = fig.add_subplot(grid[row, col + 3 * j : col + 3 * j + 3])
            axes.append(ax)
            ax.imshow(np.where(picture[..., 3] > 0, picture[..., :3].mean(-1), np.nan), cmap="RdBu_r", norm=norm)
            over = (picture[..., :3].max(-1) > past) & (picture[..., 3] == 1.0)  # silhouette pixels: too few samples
            if over.any():  # past pbrt's 1.01 under uniform light, beyond error and noise: it gains energy
                ax.contour(over, levels=[0.5], colors="k", linewidths=0.9)
            ax.set_xticks([])
            ax.set_yticks([])
            centre = picture[c, c, :3].mean()
            ax.set_title(f"{name}\n{what}: {centre:.3f}" if j == 0 else f"\n{what}: {centre:.3f}", fontsize=8)
    bar = fig.colorbar(axes[-1].images[0], ax=axes, fraction=0.015, pad=0.01)
    bar.set_label(
        "white furnace: radiance reflected under radiance 1 (titles: at the sphere's centre; black "
        f"outline: past {OVER}, beyond the stated error or 4 x the noise)",
        fontsize=8,
    )
    return noise


def saturation_panels(fig, grid, record: dict) -> None:
    """S11: the unclamped slides' model, its pixels past 1 coloured by their cause."""
    for k, name in enumerate(("phong-n", "rgb", "saturation")):
        desc = presets.get(name).scene((384, 192))
        cause, records = energy.saturation_causes(desc)
        desc.options.saturation = "none"
        rgb = np.clip(reference.render(desc)[..., :3], 0.0, 1.0) ** (1 / 2.2)
        for c, colour in enumerate(CAUSE_COLOURS.values()):
            rgb[cause == c] = colour
        step = grid.ncols // 3
        ax = fig.add_subplot(grid[grid.nrows - 1, step * k : step * k + step - 1])
        ax.imshow(rgb)
        ax.set_xticks([])
        ax.set_yticks([])
        counts = ", ".join(f"{c} {sum(r[c] for r in records)}" for c in energy.CAUSES)
        kd_ks = ", ".join(str(v) for v in sorted({round(r["kd_plus_ks"], 3) for r in records}))
        ax.set_title(f"S11, {name} (k_d + k_s = {kd_ks}): pixels past 1\n{counts}", fontsize=9)
        record["saturation"][name] = records


def picture_energy(args, argv) -> dict:
    from matplotlib.figure import Figure

    if not args.no_cycles:
        blender()
    record = {"albedo": [], "furnace": [], "saturation": {}}
    # 6 grid columns per albedo panel and per furnace pair (numpy, Cycles): at least 4 across, one per panel
    across = max(4, len(families()))
    rows = math.ceil(len(furnace_spheres()) / across)
    fig = Figure(figsize=(4 * across, 17 * (2.25 + 0.8 * rows) / 4.65), dpi=100)
    ratios = (1.25, *(0.8,) * rows, 1.0)
    grid = fig.add_gridspec(rows + 2, 6 * across, height_ratios=ratios, hspace=0.42, wspace=0.35)
    fig.subplots_adjust(left=0.04, right=0.93, top=0.95, bottom=0.1)
    worst = albedo_panels(fig, grid, record)
    noise = furnace_panels(fig, grid, args, record)
    saturation_panels(fig, grid, record)
    causes = (
        "Past 1 under the slides' light, before S11's clamp, coloured by cause: red (model), the terms past 1 "
        "under a unit light (k_d (N·L) + k_s (R·V)^n > 1, which only k_d + k_s > 1 allows); orange (light), "
        "a light of I_L > 1; purple (sum), the ambient term and the lights together."
    )
    fig.text(0.01, 0.075, "\n".join(textwrap.wrap(causes, 200)), fontsize=8, va="top")
    stated = f"Albedo: Gauss-Legendre x warped trapezoid, error ≤ {worst:.1e} (core/energy.py)"
    if not args.no_cycles:
        stated += f"; Cycles: world radiance 1, 2 x {args.spp} spp, noise RMS ≤ {noise:.1e} per pixel"
    fig.text(0.01, 0.045, stated, fontsize=8)
    fig.text(0.01, 0.03, f"Rebuild: {command(argv)}", fontsize=8, color="0.4")
    fig.suptitle("Energy audit: who keeps, loses and gains energy", fontsize=14)
    lobes.save(fig, args.out)
    record |= {"albedo_error": worst, "noise_rms": noise}
    return record


# -- translate -------------------------------------------------------------------------------------------

SOURCE = reflection.DEFAULT["specular"]  # the chart: the slides' model translated to each other source


def sources() -> dict[str, tuple[float, ...]]:
    """The models the translation table starts from, each at its widths."""
    return {name: shown.translate for name, shown in SHOWN.items() if shown.translate}


def source_lobe(model: str, value: float) -> Lobe:
    params = {p.key: p.default for p in MODELS[model].params} | {MODELS[model].width.param: value}
    return Lobe(model, params | ({"f0": 1.0} if "f0" in params else {}))


def picture_translate(args, argv) -> dict:
    from matplotlib.figure import Figure

    rows = fitting.table([source_lobe(model, v) for model, values in sources().items() for v in values])
    targets = [name for name in sources() if name != SOURCE]
    fig = Figure(figsize=(5 * len(targets), 5.6), dpi=100)
    grid = fig.add_gridspec(1, len(targets), wspace=0.45)
    ns = np.geomspace(2.0, 1000.0, 10)
    samples = fitting.Samples()
    curves = {}
    axis = f"{short(SOURCE)} {MODELS[SOURCE].width.param}"
    for k, target in enumerate(targets):
        ax = fig.add_subplot(grid[0, k])
        closed = [reflection.closed_form(SOURCE, n, target) for n in ns]
        fitted = [fitting.fit(source_lobe(SOURCE, n), target, samples) for n in ns]
        ax.plot(ns, closed, color="0.3", lw=1.4, label="closed form (translate.py)")
        ax.plot(ns, [f.width for f in fitted], color=lobes.colour_of(target), lw=1.6, ls="--", label="fitted (lobes)")
        ax.set_xscale("log")
        ax.set_yscale("log" if max(closed) > 10.0 * min(closed) else "linear")  # an exponent's decades
        ax.set_xlabel(axis, fontsize=8)
        ax.set_ylabel(f"{target} {reflection.widths()[target].param}", fontsize=8)
        twin = ax.twinx()
        twin.plot(
            ns,
            [fitting.closed(source_lobe(SOURCE, n), target, samples).residual for n in ns],
            color="0.3",
            lw=0.8,
            ls=":",
        )
        twin.plot(ns, [f.residual for f in fitted], color=lobes.colour_of(target), lw=0.8, ls=":")
        twin.set_ylabel("relative residual (dotted)", fontsize=8)
        twin.set_ylim(0, 0.6)
        ax.set_title(f"{axis} -> {MODELS[target].title}", fontsize=10)
        ax.legend(fontsize=7, frameon=False, loc="upper left")
        curves[target] = {
            "n": ns.tolist(),
            "closed": closed,
            "fitted": [f.width for f in fitted],
            "fitted_residual": [f.residual for f in fitted],
        }
    fig.text(0.01, 0.01, f"Rebuild: {command(argv)}", fontsize=7, color="0.4")
    fig.suptitle(
        "Parameter translation: closed-form maps against least squares on the lobes (lights at 0, 20, "
        "40, 60 degrees, the viewer over the hemisphere)",
        fontsize=11,
    )
    fig.subplots_adjust(left=0.05, right=0.95, bottom=0.13, top=0.86)
    lobes.save(fig, args.out)
    print("| source | target | closed form | residual | fitted | residual | scale (fitted) |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        print(
            f"| {r['source']} {r['source_width']:g} | {r['target']} | {r['closed']:.4g} | {r['closed_residual']:.3f} "
            f"| {r['fitted']:.4g} | {r['fitted_residual']:.3f} | {r['fitted_scale']:.3g} |"
        )
    return {"table": rows, "curves": curves}


# -- slices ----------------------------------------------------------------------------------------------


def slice_axes(fig, spec, s: slices.Slice, signed: bool):
    """One slice, theta_h to the right and theta_d up in degrees, with its colour bar in decades."""
    from matplotlib import cm, colors

    ax = fig.add_subplot(spec)
    ax.imshow(slices.colours(s, signed), extent=(0, 90, 0, 90), interpolation="nearest")
    ax.set_xlabel("θh (deg)", fontsize=8)
    ax.set_ylabel("θd (deg)", fontsize=8)
    ax.set_xticks(range(0, 91, 15))
    ax.set_yticks(range(0, 91, 15))
    ax.tick_params(labelsize=7)
    top = slices.scale_of(s)
    ramp = colors.LinearSegmentedColormap.from_list("slice", slices.SIGNED if signed else slices.RAMP)
    bar = fig.colorbar(cm.ScalarMappable(colors.Normalize(0.0, 1.0), ramp), ax=ax, fraction=0.046, pad=0.03)
    if signed:
        shares = [10.0**-k for k in range(slices.DECADES - 2)]  # the last decades crowd 0
        values = [*shares, 0.0, *(-x for x in reversed(shares))]
        levels = [0.5 * (1.0 + float(slices.signed_level(np.array(v), 1.0))) for v in values]
        bar.set_ticks(levels, labels=[f"{v * top:+.2g}" if v else "0" for v in values])
    else:
        bar.set_ticks([k / slices.DECADES for k in range(slices.DECADES + 1)])
        bar.set_ticklabels([f"{top * 10.0 ** (k - slices.DECADES):.2g}" for k in range(slices.DECADES + 1)])
    bar.ax.tick_params(labelsize=7)
    ax.set_title(s.title if signed else f"{s.title}: f", fontsize=9)
    return ax


def picture_slices(args, argv) -> dict:
    """Each model's image slice, its f at the width the closed-form maps give for the default material's
    (Phong n = 20), and below, each consecutive pair's signed difference."""
    from matplotlib.figure import Figure

    material = Material()
    drawn = [Lobe(m, matched_params(material, m), label=short(m)) for m in args.models]
    phi_d = math.radians(args.phi_d)
    cuts = [slices.image_slice(lobe, args.size, phi_d) for lobe in drawn]
    pairs = [slices.difference(a, b) for a, b in itertools.pairwise(cuts)]
    rows, columns = 1 + bool(pairs), len(cuts)
    fig = Figure(figsize=(3.8 * columns, 3.3 * rows + 1.0), dpi=100)
    grid = fig.add_gridspec(rows, columns)
    for c, s in enumerate(cuts):
        slice_axes(fig, grid[0, c], s, False)
    for c, s in enumerate(pairs):
        slice_axes(fig, grid[1, c], s, True)
    title = (
        f"BRDF slices at φd = {args.phi_d:g}° (Rusinkiewicz; BRDF Explorer's image slice): f on a log scale, "
        f"{slices.DECADES} decades below each peak; pairs f_a − f_b, signed (red: a above b), symlog; grey "
        "checker: L or V below the horizon"
    )
    fig.suptitle(textwrap.fill(title, 60 * columns), fontsize=9)
    fig.text(0.01, 0.01, f"Rebuild: {command(argv)}", fontsize=7, color="0.4")
    fig.subplots_adjust(left=0.06, right=0.9, bottom=0.12, top=0.84, wspace=0.5, hspace=0.35)
    lobes.save(fig, args.out)

    def figures(s: slices.Slice) -> dict:
        peak, th, td = s.peak
        return {
            "title": s.title,
            "peak": peak,
            "at_theta_h": th,
            "at_theta_d": td,
            "masked": int(np.isnan(s.values).sum()),
        }

    for s in cuts + pairs:
        print(f"{s.title}: largest |value| {s.peak[0]:.4g} at theta_h {s.peak[1]:.1f}, theta_d {s.peak[2]:.1f} deg")
    record = {"phi_d": args.phi_d, "size": args.size, "decades": slices.DECADES}
    record["models"] = [
        {"model": lobe.model, "params": lobe.params, **figures(s)} for lobe, s in zip(drawn, cuts, strict=True)
    ]
    return {**record, "differences": [figures(s) for s in pairs]}


def main(argv: list[str]) -> int:
    args = arguments(argv)
    make = {"lobes": picture_lobes, "lobe-mesh": picture_lobe_mesh, "energy": picture_energy}
    make["translate"] = picture_translate
    make["slices"] = picture_slices
    record = make[args.picture](args, argv)
    save_json(args.out, {"command": command(argv), **record})
    print(f"{args.picture}: {args.out.resolve()} (+ .json)")
    return 0


if __name__ == "__main__":
    sys.exit(main(lab.arguments()))
