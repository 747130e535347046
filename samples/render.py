"""Render a slide scene headless to float EXR, with a JSON record beside it.

    python samples/render.py --preset phong-n --renderer nodes --size 512 256 --out out/phong-n.exr
    blender --background --python samples/render.py -- --preset phong-n --out out/phong-n.exr
    python samples/render.py --list
    python samples/render.py --preset model-ladder --renderer reference --probe 256 100 --out out/ladder.exr

FILE.json holds the complete scene description (camera, objects, materials, lights, settings), enough
to recompute the image, plus the renderer's settings and times. --probe X Y (from the top left) prints
the pixel inspector's numbers at that pixel (core/probe.py: N, L, V, R, H and each term from each light,
on the render's own passes where it has them, else on the reference's geometry) beside the rendered value,
and writes the lobe plot of that pixel's geometry as FILE-probe-X-Y.png. Bad arguments: one line on
stderr, exit code 2, nothing written; so is an output that cannot be written (checked before any work
where it can be: a folder in the way, a folder that takes no file, a size the address-space limit leaves no
room for; a full disk when it happens, the previous files kept). SIGINT, SIGTERM or SIGHUP: one line, exit
128 + the signal's number, the previous files kept and no temporary left (core/interrupt.py).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import lab

lab.load()
from illumination_lab.core import exr, interrupt  # noqa: E402
from illumination_lab.renderers.registry import (  # noqa: E402  (importing it needs no bpy)
    OPTIONS,
    RENDERERS,
    CannotRender,
    conflict,
    prepare_blender,
    stated_options,
)


class Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2, as every entry point does
        self.exit(2, f"render.py: error: {message}\n")


def arguments(argv: list[str]) -> argparse.Namespace:
    parser = Parser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--preset", help="slide scene to render (see --list)")
    parser.add_argument("--scene", type=Path, help="render a scene description JSON instead of a preset")
    parser.add_argument("--renderer", default="nodes", choices=list(RENDERERS), help="render path (default: nodes)")
    parser.add_argument("--size", nargs=2, type=int, metavar=("W", "H"), help="resolution (default: the preset's)")
    parser.add_argument("--saturation", choices=("clamp", "normalize", "none"), help="override the scene's (S11)")
    parser.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="MATERIAL.KEY=VALUE",
        help="override a material's value (MATERIAL * for all): left.specular=ggx, *.roughness=0.3, left.Od=[1,0,0]",
    )
    for key, option in OPTIONS.items():
        parser.add_argument(f"--{key}", help=f"{option.meaning} (renderers that take it)")
    parser.add_argument("--out", type=output_file, help="output image, .exr")
    parser.add_argument("--probe", nargs=2, type=int, metavar=("X", "Y"), help="inspect pixel X, Y (from top left)")
    parser.add_argument("--list", action="store_true", help="print the presets and exit")
    args = parser.parse_args(argv)
    if args.list:
        return args
    if (args.preset is None) == (args.scene is None):
        parser.error("give exactly one of --preset NAME or --scene FILE.json")
    if args.size is not None and not all(1 <= v <= 8192 for v in args.size):
        parser.error(f"--size {args.size[0]} {args.size[1]}: width and height must be in [1, 8192]")
    if args.out is None or args.out.suffix.lower() != ".exr":
        parser.error(f"--out {args.out}: give an output path ending in .exr")
    for key, option in OPTIONS.items():
        value = getattr(args, key)
        if value is None:
            continue
        if key not in RENDERERS[args.renderer].options:
            takers = [r for r, spec in RENDERERS.items() if key in spec.options]
            parser.error(
                f"--{key} does not apply to renderer {args.renderer!r} (only to: {', '.join(takers) or 'none'})"
            )
        try:
            setattr(args, key, option.parse(value))
        except ValueError as err:
            parser.error(f"--{key}: {err}")
    clash = conflict([key for key in OPTIONS if getattr(args, key) is not None])
    if clash:
        parser.error(clash)
    folder = args.out.resolve().parent
    if not folder.is_dir():
        parser.error(f"--out {args.out}: folder {folder} does not exist")
    targets = [args.out, args.out.with_suffix(".json")] + ([probe_plot(args.out, *args.probe)] if args.probe else [])
    reason = exr.cannot_write(targets)
    if reason:
        parser.error(f"--out {args.out}: {reason}")
    return args


def output_file(text: str) -> Path:
    """--out's path; one ending in a slash names a folder, which Path would silently drop."""
    if text.endswith(("/", os.sep)):
        raise argparse.ArgumentTypeError(f"{text} ends in a slash, naming a folder; give a file ending in .exr")
    return Path(text)


def probe_plot(out: Path, x: int, y: int) -> Path:
    """Where --probe X Y writes the lobe plot of the pixel's geometry."""
    return out.with_name(f"{out.stem}-probe-{x}-{y}.png")


def integer(text: str) -> int:
    """A JSON integer; past Python's limit of 4300 digits, a message for a user rather than a programmer."""
    if len(text) > 4300:
        raise ValueError(f"an integer of {len(text.lstrip('-'))} digits, too long to read")
    return int(text)


def scene_from_args(args):
    """The scene description to render, or a one-line error (exit 2)."""
    from illumination_lab.core import presets
    from illumination_lab.core.scene import Scene, read_file

    if args.preset is not None:
        try:
            preset = presets.get(args.preset)
        except KeyError as err:
            Parser().error(err.args[0])
        return preset.scene(tuple(args.size) if args.size else presets.DEFAULT_RESOLUTION)
    try:
        desc = Scene.from_dict(json.loads(read_file(args.scene).decode("utf-8"), parse_int=integer))
    except (OSError, RecursionError, ValueError) as err:  # ValueError: not UTF-8, not JSON, or the gate's SceneError
        Parser().error(f"--scene {args.scene}: {' '.join(str(err).split())}")
    if args.size:
        desc.camera.resolution = tuple(args.size)
    return desc


def overridden(desc, settings: list[str]):
    """`desc` with each --set MATERIAL.KEY=VALUE applied (VALUE as JSON, else a string), or a one-line error."""
    from illumination_lab.core.scene import SceneError, with_setting

    for text in settings:
        path, sep, raw = text.partition("=")
        material, dot, key = path.rpartition(".")
        if not sep or not dot or not material or not key:
            Parser().error(f"--set {text}: expected MATERIAL.KEY=VALUE, such as left.specular=ggx")
        try:
            value = json.loads(raw)
        except ValueError:
            value = raw
        try:
            desc = with_setting(desc, material, key, value)
        except SceneError as err:
            Parser().error(f"--set {text}: {err}")
    return desc


def main(argv: list[str]) -> int:
    interrupt.catch("render.py: interrupted by {}: nothing published, the previous output kept".format)
    try:
        try:
            return render(argv)
        except Exception:  # after a signal, a failure is its doing (a child process the same Ctrl-C ended)
            interrupt.check()
            raise
    except interrupt.Interrupted as err:
        return interrupt.say(err)


def render(argv: list[str]) -> int:
    args = arguments(argv)
    if args.list:
        from illumination_lab.core.presets import PRESETS

        for p in PRESETS.values():
            print(f"{p.name:12s} {p.slide:3s} {p.title}: {p.summary}")
        return 0
    desc = overridden(scene_from_args(args), args.set)
    if args.saturation:
        desc.options.saturation = args.saturation
    if args.probe and not all(0 <= v < n for v, n in zip(args.probe, desc.camera.resolution, strict=True)):
        w, h = desc.camera.resolution
        Parser().error(f"--probe {args.probe[0]} {args.probe[1]}: outside the {w} x {h} image")
    renderer = RENDERERS[args.renderer]
    reason = renderer.cannot_render(desc)
    if reason:
        Parser().error(f"--renderer {args.renderer} cannot render {args.preset or args.scene}: {reason}")
    if renderer.needs_blender:
        interrupt.blender_calls()
        prepare_blender()  # the add-on's data side alone, as a render worker: its interface costs start-up time
    too_big = lab.too_big(*desc.camera.resolution)  # with bpy mapped, where it renders in Blender
    if too_big:
        Parser().error(f"--size: {too_big}")
    options = {k: getattr(args, k) for k in OPTIONS if getattr(args, k) is not None}
    options = stated_options(args.renderer, options, args.preset)  # a preset's Cycles target, unless told
    try:
        result = renderer.run(desc, **options)
    except CannotRender as err:  # a limit only the render itself finds (Cycles' shader compiler)
        Parser().error(f"--renderer {args.renderer} cannot render {args.preset or args.scene}: {err}")
    except MemoryError:  # beyond the estimate of lab.too_big: still one line
        Parser().error(f"--size: out of memory rendering {' x '.join(map(str, desc.camera.resolution))}")
    scene = result.scene.to_dict()
    interrupt.check()  # a signal while Blender may have been the caller: recorded only
    try:
        exr.write_render(
            args.out, result.rgba, scene, args.renderer, result.seconds, result.settings, preset=args.preset
        )
    except OSError as err:  # a full disk, a file-size limit: the previous files are kept
        Parser().error(f"--out {args.out}: not written ({' '.join(str(err).split())}); the previous files kept")
    print(f"{args.renderer} {args.preset or args.scene}: {result.seconds['render']:.3f} s -> {args.out} (+ .json)")
    if args.probe:
        inspect(result, args.renderer, *args.probe, args.out)
    return 0


def inspect(result, name: str, x: int, y: int, out: Path) -> None:
    """--probe: the inspector's numbers beside the rendered pixel, and the lobe plot of the pixel's geometry."""
    from illumination_lab.core import lobes, probe

    passes = result.passes if {"Position", "Normal", "index"} <= set(result.passes) else None
    found = probe.probe(result.scene, x, y, passes)
    print("\n".join(probe.lines(found, {name: result.rgba})))
    fig = probe.figure(result.scene, found)
    if fig is not None:
        path = probe_plot(out, x, y)
        lobes.save(fig, path)
        print(f"lobe plot of the pixel: {path}")


if __name__ == "__main__":
    sys.exit(main(lab.arguments()))
