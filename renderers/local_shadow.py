"""The local model with ray-traced shadows (S16b: Whitted depth 1), rendered in a process of its own.

OSL's `trace()` gives each light its blocking factor (nodes/osl.py). The OSL Script node needs
Blender's bundled OpenImageIO, while the sheets need the pip one (it can draw text): both are called
`OpenImageIO`, so a process gets one of them. `render(desc)` therefore runs this file as a script
(the PyPI bpy's Python, or Blender itself with --python) and reads back the EXR it writes.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]  # the add-on package
TIMEOUT = 600


def command(scene_json: Path, out: Path) -> list[str]:
    import bpy

    if bpy.app.binary_path:  # inside Blender: run Blender itself, headless
        return [
            bpy.app.binary_path,
            "--background",
            "--factory-startup",
            "--python",
            __file__,
            "--",
            str(scene_json),
            str(out),
        ]
    return [sys.executable, __file__, str(scene_json), str(out)]


def render(desc):
    """The local model times each light's ray-traced visibility (S16b: Whitted depth 1), via OSL, in a
    child process; returns a renderers.Result."""
    from ..core import exr, illumination
    from .result import Result

    with tempfile.TemporaryDirectory(prefix="il-osl-") as tmp:
        scene_json, out = Path(tmp) / "scene.json", Path(tmp) / "passes.exr"
        scene_json.write_text(json.dumps(desc.to_dict()))
        start = time.perf_counter()
        # The child's own temporaries (Blender's folder, compiled OSL) in this folder: a child that a terminal's
        # Ctrl-C ends leaves them, and they go with it.
        env = {**os.environ, "TMPDIR": tmp}
        done = subprocess.run(command(scene_json, out), capture_output=True, text=True, timeout=TIMEOUT, env=env)
        if done.returncode != 0 or not out.exists():
            tail = (done.stderr or done.stdout).strip().splitlines()[-3:]
            raise RuntimeError(f"the OSL shadow render failed (exit {done.returncode}): {' | '.join(tail)}")
        total = time.perf_counter() - start
        times = json.loads(next(line for line in done.stdout.splitlines() if line.startswith("{")))
        layers = exr.read_passes(out)
    passes = {name: layers[name] for name in ("Depth", "Position", "Normal")}
    passes["index"] = layers["IndexOB"][..., 0].round().astype(int) - 1
    rgba = layers["Combined"]
    if desc.options.saturation == "normalize":
        rgba = illumination.normalize_image(rgba)
    settings = {
        "engine": "CYCLES",
        "shading_system": "OSL",
        "device": "CPU",
        "samples": 1,
        "process": "child",
        "process_seconds": total,
    }
    return Result(rgba, desc, {"build": times["build"], "render": times["render"]}, settings, passes)


def _child(scene_json: Path, out: Path) -> None:
    """In the child: Blender's own OpenImageIO first, then build, render with OSL, write `out`."""
    import importlib.util

    import bpy

    version = f"python{sys.version_info.major}.{sys.version_info.minor}"
    sys.path.insert(0, str(Path(bpy.utils.system_resource("PYTHON")) / "lib" / version / "site-packages"))
    spec = importlib.util.spec_from_file_location(
        "illumination_lab", ROOT / "__init__.py", submodule_search_locations=[str(ROOT)]
    )
    package = importlib.util.module_from_spec(spec)
    sys.modules["illumination_lab"] = package
    spec.loader.exec_module(package)
    from illumination_lab.addon import build, session
    from illumination_lab.core.scene import Scene
    from illumination_lab.renderers.passes import configure_emission_path

    session.prepare()
    desc = Scene.from_dict(json.loads(scene_json.read_text()))
    start = time.perf_counter()
    scene = build.lab_scene()
    scene.render.engine = "CYCLES"
    scene.cycles.shading_system = True  # OSL, CPU only: set before the Script nodes compile
    build.build_scene(
        desc, scene, build.BuildSpec(shadows=build.Shadows.RAYS)
    )  # numbers the objects' pass index in description order
    configure_emission_path(scene)
    scene.cycles.shading_system = True
    built = time.perf_counter() - start
    scene.render.filepath = str(out)
    start = time.perf_counter()
    bpy.ops.render.render(write_still=True, scene=scene.name)
    print(json.dumps({"build": built, "render": time.perf_counter() - start}))


if __name__ == "__main__":
    # Run as a script, this folder leads sys.path, and its cycles.py would stand in for Blender's add-on.
    sys.path = [p for p in sys.path if Path(p or ".").resolve() != Path(__file__).resolve().parent]
    args = sys.argv[sys.argv.index("--") + 1 :] if "--" in sys.argv else sys.argv[1:]
    _child(Path(args[0]), Path(args[1]))
