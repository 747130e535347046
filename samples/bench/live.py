"""Two studies of what a user waits for (issue 24, items 2 and 3; docs/bench.md, "Live edits" and "The
command line's fixed costs"):

- `live`: the edit-to-frame latency of the live groups (renderers/live.py) per kind of edit: the wall time
  from the property set to the frame's pixels in numpy, the median of the run's rounds, each round also
  timing the one-shot build + render of the same scene (the `nodes` renderer as shipped), so each
  latency is a ratio to it;
- `command-line`: `samples/render.py` for one node render, end to end in a fresh process (interpreter and
  bpy start-up, build, render, write), against the render alone as its own JSON records it; and a sweep
  of N renders in one process (`samples/sheets.py sweep --jobs 1`) against N runs of render.py, and each
  render more in it against one run of the renderer in this process.
"""

from __future__ import annotations

import json
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

from illumination_lab.renderers.registry import RENDERERS

from .config import SizePlan
from .scenes import scene
from .study import Bench

SAMPLES = Path(__file__).resolve().parents[1]


def _illumination_node(scene):
    from illumination_lab.addon.describe import described_objects
    from illumination_lab.nodes.material import illumination_node

    return illumination_node(described_objects(scene)[0].active_material)


def _light(scene):
    from illumination_lab.nodes.light_groups import scene_lights

    return scene_lights(scene)[0]


def _socket(scene, key: str):
    """The first slide material's group-node input for the parameter `key` (its label in core.parameters)."""
    from illumination_lab.nodes.material import material_params, models_of

    node = _illumination_node(scene)
    return node.inputs[material_params(models_of(node))[key].label]


def _set(target: Callable, attr: str, a, b) -> Callable:
    """An edit (scene, k) -> None setting target(scene).attr to a on even k, b on odd k."""
    return lambda scene, k: setattr(target(scene), attr, a if k % 2 == 0 else b)


def _fog_distance(scene, k: int) -> None:
    settings = scene.illumination_lab
    settings.use_fog = True
    settings.z_b = settings.z_a + (2.0 if k % 2 == 0 else 8.0)


# Each kind of edit the panel makes, as the k-th change of a built `rgb` scene: every call changes the image.
EDITS: dict[str, Callable] = {
    "k_d": _set(lambda scene: _socket(scene, "kd"), "default_value", 0.5, 0.8),
    "model parameter (Phong n)": _set(lambda scene: _socket(scene, "n"), "default_value", 8.0, 20.0),
    "light location": _set(_light, "location", (2.5, -2.0, 2.0), (2.0, -2.0, 2.0)),
    "light power": _set(lambda scene: _light(scene).data, "energy", 0.5, 0.8),
    "fog on/off": _set(lambda scene: scene.illumination_lab, "use_fog", True, False),
    "fog distance": _fog_distance,
}
TARGET_S = 0.1  # issue 24: the next 512 x 512 frame after an edit in at most 0.1 s


def plan_live(b: Bench, plan: SizePlan) -> None:
    """A row per kind of edit at the plan's size: edit-to-frame latency against the one-shot render."""
    from illumination_lab.addon import build
    from illumination_lab.addon.build import BuildSpec, Graphs
    from illumination_lab.renderers.live import LiveFrames

    desc = b.desc("local", plan.size)
    one_shot = lambda: RENDERERS["nodes"].run(desc)  # noqa: E731  (a scene of its own: the lab scene stays)
    one_shot()  # warm-up
    for name, edit in EDITS.items():
        shots, latencies, shown, phases = [], [], [], []
        scene = build.lab_scene()
        build.build_scene(desc, scene, BuildSpec(graphs=Graphs.LIVE))
        with LiveFrames(scene) as frames:
            frames.frame()  # the first frame syncs everything: the session is kept from here on
            for k in range(b.config.runs):
                start = time.perf_counter()
                one_shot()
                shots.append(time.perf_counter() - start)
                b.profiler.start()
                start = time.perf_counter()
                edit(scene, k)
                frames.frame()
                latencies.append(time.perf_counter() - start)
                shown.append(latencies[-1] - frames.phases["save"] - frames.phases["read"])  # the UI reads nothing
                steps = {"edit": latencies[-1] - sum(frames.phases.values()), **frames.phases}
                phases.append({**steps, **{f"cycles {n}": t for n, t in b.profiler.phases().items()}})
        latency, shot = statistics.median(latencies), statistics.median(shots)
        row = {
            "edit": name,
            "preset": b.config.presets["local"],
            "size": f"{plan.size}x{plan.size}",
            "runs": b.config.runs,
            "latency_s": latency,
            "latency_runs": latencies,
            "shown_s": statistics.median(shown),
            "one_shot_s": shot,
            "ratio": latency / shot,
            "phases": {
                key: statistics.median(p.get(key, 0.0) for p in phases) for key in {k for p in phases for k in p}
            },
        }
        b.live.append(row)
        print(f"  {name:<26} {latency:.3f} s, {row['ratio']:.2f} x the one-shot {shot:.3f} s", flush=True)


def _run(cmd: list[str]) -> float:
    start = time.perf_counter()
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    seconds = time.perf_counter() - start
    if done.returncode != 0:
        tail = " | ".join((done.stderr or done.stdout).strip().splitlines()[-3:])
        raise RuntimeError(f"{' '.join(cmd[1:3])} failed (exit {done.returncode}): {tail}")
    return seconds


def plan_command_line(b: Bench, plan: SizePlan) -> None:
    """render.py end to end against the render alone, and a sweep of N in one process against N renders,
    at plan.size x plan.size / 2 (issue 24: 512 x 256 at 512)."""
    w, h = plan.size, plan.size // 2
    n = b.config.sweep_renders
    with tempfile.TemporaryDirectory(prefix="il-bench-cli-") as tmp:
        out = Path(tmp) / "rgb.exr"
        render = [sys.executable, str(SAMPLES / "render.py"), "--preset", "rgb", "--renderer", "nodes"]
        render += ["--size", str(w), str(h), "--out", str(out)]

        def sweep(renders: int) -> list[str]:
            values = ",".join(str(5 * (k + 1)) for k in range(renders))
            cmd = [sys.executable, str(SAMPLES / "sheets.py"), "sweep", "--sweep", f"n={values}", "--preset", "rgb"]
            return [*cmd, "--renderers", "nodes", "--jobs", "1", "--no-cache", "--size", str(w), str(h), "--out", tmp]

        runs = {"bpy": [], "render.py": [], "render": [], "build": [], "sweep 1": [], "sweep N": [], "run": []}
        desc = scene("rgb", w, h)
        RENDERERS["nodes"].run(desc)  # warm-up of the in-process run
        for _ in range(b.config.command_line_runs):
            start = time.perf_counter()
            RENDERERS["nodes"].run(desc)  # what a sweep's cell renders: build, render, EXR read, in this process
            runs["run"].append(time.perf_counter() - start)
            runs["bpy"].append(_run([sys.executable, "-c", "import bpy"]))
            runs["render.py"].append(_run(render))
            record = json.loads(out.with_suffix(".json").read_text())
            runs["render"].append(record["render_seconds"])
            runs["build"].append(record["render"]["build_seconds"])
            runs["sweep 1"].append(_run(sweep(1)))
            runs["sweep N"].append(_run(sweep(n)))
    med = {key: statistics.median(v) for key, v in runs.items()}
    row = {
        "size": f"{w}x{h}",
        "runs": b.config.command_line_runs,
        "end_to_end_s": med["render.py"],
        "render_s": med["render"],
        "build_s": med["build"],
        "bpy_start_s": med["bpy"],
        "fixed_s": med["render.py"] - med["build"] - med["render"],
        "end_to_end_ratio": med["render.py"] / med["render"],
        "sweep_renders": n,
        "sweep_1_s": med["sweep 1"],
        "sweep_s": med["sweep N"],
        "sweep_ratio": med["sweep N"] / (n * med["render.py"]),  # against N runs of render.py
        "sweep_marginal_s": (med["sweep N"] - med["sweep 1"]) / (n - 1),  # a render more in the sweep
        "run_s": med["run"],
        "sweep_marginal_ratio": (med["sweep N"] - med["sweep 1"]) / (n - 1) / med["run"],  # against a run here
    }
    b.command_line.append(row)
    print(
        f"  render.py {w}x{h}: {row['end_to_end_s']:.2f} s end to end, render alone {row['render_s']:.3f} s "
        f"(bpy start-up {row['bpy_start_s']:.2f} s); sweep of {n}: {row['sweep_s']:.2f} s = {row['sweep_ratio']:.2f} "
        f"x {n} runs of render.py, each render more {row['sweep_marginal_ratio']:.2f} x a run here",
        flush=True,
    )
