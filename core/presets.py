"""The slides' example scenes as scene descriptions: the one source every builder and test reads.

Each value comes from a table of SLIDES.md (T1-T6); where the slides leave a value open the choice is
the one SLIDES.md states (k_d = 0.4 for T4 and T5, the camera and the sphere layout).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

from .scene import Camera, Light, Material, Object, Options, Scene

DEFAULT_RESOLUTION = (512, 256)
SPHERE_X = (-2.5, 0.0, 2.5)  # left, centre, right: unit spheres 0.5 apart
SPHERE_NAMES = ("Left", "Centre", "Right")
SEGMENTS, RINGS = 256, 128  # tessellation: see README "Accuracy" for the error it costs


def slide_point(x: float, y: float, z: float) -> tuple[float, float, float]:
    """The slides' OpenGL-style point (y up, viewer towards +z) in Blender's z-up frame."""
    return (float(x), float(-z), float(y))


def front_camera(resolution: tuple[int, int], distance: float = 10.0) -> Camera:
    """A camera on -Y looking along +Y at the origin; 2*atan(0.4) wide, so all three spheres fit."""
    return Camera(
        matrix_world=((1.0, 0.0, 0.0, 0.0), (0.0, 0.0, -1.0, -distance), (0.0, 1.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0)),
        type="PERSP",
        fov_x=2.0 * math.atan(0.4),
        resolution=tuple(resolution),
    )


def slide_light(intensity: float | tuple[float, float, float] = 0.8) -> Light:
    """The slides' point light at (2, 2, 2), intensity I_L."""
    color = (intensity,) * 3 if isinstance(intensity, int | float) else tuple(intensity)
    return Light(name="Light", type="point", location=slide_point(2, 2, 2), color=color)


def three_spheres(
    resolution: tuple[int, int], materials: list[Material], lights: list[Light], ambient, options: Options
) -> Scene:
    names = [n.lower() for n in SPHERE_NAMES]
    return Scene(
        camera=front_camera(resolution),
        objects=[
            Object(name=n, material=m, center=(x, 0.0, 0.0), segments=SEGMENTS, rings=RINGS)
            for n, m, x in zip(SPHERE_NAMES, names, SPHERE_X, strict=True)
        ],
        materials=dict(zip(names, materials, strict=True)),
        lights=lights,
        ambient=tuple(float(a) for a in ambient),
        options=options,
    )


@dataclass(frozen=True)
class Preset:
    name: str
    slide: str  # the SLIDES.md entry it reproduces
    title: str
    summary: str  # one line, shown as the tooltip
    build: Callable[[tuple[int, int]], Scene]

    def scene(self, resolution: tuple[int, int] = DEFAULT_RESOLUTION) -> Scene:
        return self.build(tuple(resolution))


WHITE = (1.0, 1.0, 1.0)
AMBIENT_ONLY = Options(ambient=True, diffuse=False, specular=False)
DIFFUSE = Options(ambient=True, diffuse=True, specular=False)
PHONG = Options(ambient=True, diffuse=True, specular=True)


def _ambient(res):
    mats = [Material(ka=ka, kd=0.0, ks=0.0) for ka in (0.4, 0.8, 0.6)]
    return three_spheres(res, mats, [], (1.0, 1.0, 1.0), AMBIENT_ONLY)


def _diffuse_ka(res):
    mats = [Material(ka=ka, kd=0.4, ks=0.0) for ka in (0.4, 0.8, 0.6)]
    return three_spheres(res, mats, [slide_light(0.8)], (0.5,) * 3, DIFFUSE)


def _diffuse_kd(res):
    mats = [Material(ka=0.4, kd=kd, ks=0.0) for kd in (0.4, 0.8, 0.6)]
    return three_spheres(res, mats, [slide_light(0.8)], (0.5,) * 3, DIFFUSE)


def _phong_n(res):
    mats = [Material(ka=0.4, kd=0.4, ks=0.8, n=n) for n in (20.0, 5.0, 40.0)]
    return three_spheres(res, mats, [slide_light(0.8)], (0.5,) * 3, PHONG)


def _phong_ks(res):
    mats = [Material(ka=0.4, kd=0.4, ks=ks, n=5.0) for ks in (0.4, 0.8, 0.6)]
    return three_spheres(res, mats, [slide_light(0.8)], (0.5,) * 3, PHONG)


def _rgb(res):
    mats = [
        Material(ka=0.4, kd=0.8, ks=0.7, n=n, Od=od, Os=WHITE)
        for od, n in (((0.0, 1.0, 0.0), 20.0), ((1.0, 0.0, 0.0), 5.0), ((0.0, 0.0, 1.0), 40.0))
    ]
    return three_spheres(res, mats, [slide_light((0.8, 0.8, 0.8))], (0.5, 0.5, 0.5), PHONG)


PRESETS: dict[str, Preset] = {
    p.name: p
    for p in (
        Preset("ambient", "T1", "Ambient", "T1: I = I_a k_a with I_a = 1, k_a = 0.4 / 0.8 / 0.6", _ambient),
        Preset(
            "diffuse-ka",
            "T2",
            "Diffuse, k_a varies",
            "T2: Lambert, I_a = 0.5, I_L = 0.8, k_d = 0.4, k_a = 0.4 / 0.8 / 0.6",
            _diffuse_ka,
        ),
        Preset(
            "diffuse-kd",
            "T3",
            "Diffuse, k_d varies",
            "T3: Lambert, I_a = 0.5, I_L = 0.8, k_a = 0.4, k_d = 0.4 / 0.8 / 0.6",
            _diffuse_kd,
        ),
        Preset(
            "phong-n", "T4", "Phong, n varies", "T4: Phong, k_a = 0.4, k_d = 0.4, k_s = 0.8, n = 20 / 5 / 40", _phong_n
        ),
        Preset(
            "phong-ks",
            "T5",
            "Phong, k_s varies",
            "T5: Phong, k_a = 0.4, k_d = 0.4, n = 5, k_s = 0.4 / 0.8 / 0.6",
            _phong_ks,
        ),
        Preset(
            "rgb", "T6", "Colour", "T6: RGB, O_d green / red / blue, k_a 0.4, k_d 0.8, k_s 0.7, n = 20 / 5 / 40", _rgb
        ),
    )
}


def get(name: str) -> Preset:
    """The preset called `name`; KeyError names the known ones."""
    try:
        return PRESETS[name]
    except KeyError:
        raise KeyError(f"unknown preset {name!r}; known: {', '.join(PRESETS)}") from None
