"""A description built in Blender reads back as itself: describe(build(desc)) == desc, for every preset
and for random scenes. Blender stores floats in float32, so floats compare to float32 precision (a few
units in the last place of their own size) and everything else exactly."""

import copy
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings

from illumination_lab.addon import build
from illumination_lab.addon.describe import describe
from illumination_lab.core import presets
from illumination_lab.core.scene import Light, Scene
from support.strategies import descriptions
from support.stress import STRESS

ULPS = 4  # float32 rounding of a value, and of the few float32 steps Blender takes between a setting and its RNA
EPS32 = 2.0**-23
TINY32 = float(np.finfo(np.float32).tiny)  # below it float32 has no precision left (or flushes to 0)


def close(a: float, b: float, scale: float) -> bool:
    return abs(a - b) <= ULPS * EPS32 * scale + TINY32


def canonical(desc: Scene) -> dict:
    """`desc` in the form describe() gives it back: objects and lights in describe's order (by name), light
    directions as unit vectors (every path normalises them), and no cone for a light that is not a spot
    (Blender's point and sun lights have no spot size: describe gives the default)."""
    d = copy.deepcopy(desc).to_dict()
    d["objects"].sort(key=lambda o: o["name"])
    d["lights"].sort(key=lambda li: li["name"])
    for li in d["lights"]:
        li["direction"] = tuple(np.divide(li["direction"], math.hypot(*li["direction"])))
        if li["type"] != "spot":
            li["spot_angle"] = Light.spot_angle
    return d


def mismatches(got, want, where="scene") -> list[str]:
    """Where `got` differs from `want`: floats by more than ULPS float32 steps of their own size (a
    vector's: its largest entry), anything else at all."""
    if isinstance(want, dict):
        if set(got) != set(want):
            return [f"{where}: keys {sorted(got)} != {sorted(want)}"]
        return [m for k in want for m in mismatches(got[k], want[k], f"{where}.{k}")]
    if where.endswith("matrix_world"):  # rotation entries at the size of 1, the translation at its own
        g, w = np.asarray(got), np.asarray(want)
        scale = np.array([[1.0, 1.0, 1.0, max(1e-30, np.abs(w[:3, 3]).max())]] * 4)
        bad = np.abs(g - w) > ULPS * EPS32 * scale + TINY32
        return [f"{where}: {g.tolist()} != {w.tolist()}"] if bad.any() else []
    if isinstance(want, list | tuple):
        if not isinstance(got, list | tuple) or len(got) != len(want):
            return [f"{where}: {got!r} != {want!r}"]
        if want and all(isinstance(x, float) for x in want):
            scale = max(abs(x) for x in want)
            if not all(close(a, b, scale) for a, b in zip(got, want, strict=True)):
                return [f"{where}: {tuple(got)} != {tuple(want)}"]
            return []
        return [m for k, (a, b) in enumerate(zip(got, want, strict=True)) for m in mismatches(a, b, f"{where}[{k}]")]
    if isinstance(want, float) and isinstance(got, float):
        return [] if close(got, want, abs(want)) else [f"{where}: {got!r} != {want!r}"]
    return [f"{where}: {got!r} != {want!r}"] if got != want or type(got) is not type(want) else []


def round_trip(bpy, desc: Scene) -> list[str]:
    build.build_scene(copy.deepcopy(desc), build.lab_scene())
    return mismatches(describe(build.lab_scene()).to_dict(), canonical(desc))


@pytest.mark.parametrize("name", list(presets.PRESETS))
def test_every_preset_reads_back_as_built(bpy, name):
    """Built by the Build Slide Scene operator, as the panel and F3 build it."""
    bpy.ops.illumination_lab.build_slide_scene(preset=name, width=64, height=32)
    got = describe(bpy.data.scenes[build.LAB_SCENE]).to_dict()
    assert mismatches(got, canonical(presets.get(name).scene((64, 32)))) == []


@settings(
    max_examples=1000 if STRESS else 100,
    derandomize=True,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(desc=descriptions())
def test_random_scenes_read_back_as_built(bpy, desc):
    desc = Scene.from_dict(desc.to_dict())  # through the gate, as every entry point
    assert round_trip(bpy, desc) == []
    bpy.ops.wm.read_factory_settings(use_empty=True)  # hypothesis runs every example in one test's file


def test_the_comparison_sees_a_few_float32_steps_and_any_integer():
    """Past ULPS float32 steps a float differs; an integer differs by any amount."""
    desc = presets.get("rgb").scene((64, 32))
    want = canonical(desc)
    nudged = copy.deepcopy(want)
    nudged["materials"]["left"]["ka"] *= 1.0 + 2 * ULPS * EPS32
    nudged["objects"][0]["segments"] += 1
    assert [m.split(":")[0] for m in mismatches(nudged, want)] == [
        "scene.objects[0].segments",
        "scene.materials.left.ka",
    ]
