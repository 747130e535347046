"""The example scenes as scene descriptions: the one registry every builder and test reads.

The slides' scenes are here, in the lecture's order; those that show one reflection model (T2-T5) are
declared in that model's file (core/reflection) and assembled here. Each value comes from a table of
docs/lecture.md (T1-T6); where the slides leave a value open the choice is the one its "Open" lines state
(k_d = 0.4 for T4 and T5, the camera and the sphere layout).
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable
from dataclasses import dataclass
from functools import cache

import numpy as np

from . import reflection
from .lobes import Lobe, half_maximum
from .reflection.base import SphereRow
from .scene import Camera, Fog, Light, Material, Object, Options, Scene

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


def look_at(location, target, resolution: tuple[int, int], fov_x: float = 2.0 * math.atan(0.4)) -> Camera:
    """A perspective camera at `location` looking at `target`, its up vector in the world's X-Z plane."""
    loc = np.asarray(location, float)
    back = loc - np.asarray(target, float)
    back /= np.linalg.norm(back)
    right = np.cross((0.0, 0.0, 1.0), back)
    right /= np.linalg.norm(right)
    up = np.cross(back, right)
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = right, up, back, loc
    return Camera(
        matrix_world=tuple(tuple(float(x) for x in row) for row in m), fov_x=fov_x, resolution=tuple(resolution)
    )


def slide_light(intensity: float | tuple[float, float, float] = 0.8, at=(2, 2, 2)) -> Light:
    """A point light of intensity I_L at `at` in the slides' frame: by default the slides' (2, 2, 2)."""
    color = (intensity,) * 3 if isinstance(intensity, int | float) else tuple(intensity)
    return Light(name="Light", type="point", location=slide_point(*at), color=color)


def three_spheres(
    resolution: tuple[int, int],
    materials: list[Material],
    lights: list[Light],
    ambient,
    options: Options,
    centers=tuple((x, 0.0, 0.0) for x in SPHERE_X),
    shape: str = "sphere",
    tessellation: tuple[int, int] = (SEGMENTS, RINGS),
    fog: Fog | None = None,
) -> Scene:
    names = [n.lower() for n in SPHERE_NAMES]
    return Scene(
        camera=front_camera(resolution),
        objects=[
            Object(name=n, material=m, center=c, shape=shape, segments=tessellation[0], rings=tessellation[1])
            for n, m, c in zip(SPHERE_NAMES, names, centers, strict=True)
        ],
        materials=dict(zip(names, materials, strict=True)),
        lights=lights,
        ambient=tuple(float(a) for a in ambient),
        fog=fog or Fog(),
        options=options,
    )


@dataclass(frozen=True)
class Preset:
    name: str
    slide: str  # the docs/lecture.md entry it reproduces
    title: str
    summary: str  # one line, shown as the tooltip
    build: Callable[[tuple[int, int]], Scene]
    # The RMSE its Cycles cells stop at where the renderer's default (0.02) would take minutes: a render
    # setting, not the scene's, so the plans and the CLI apply it (sheets/plans.py stated_target).
    cycles_rmse: float | None = None

    def scene(self, resolution: tuple[int, int] = DEFAULT_RESOLUTION) -> Scene:
        """A fresh description: callers may edit it without touching the preset's shared parts."""
        return copy.deepcopy(self.build(tuple(resolution)))


WHITE = (1.0, 1.0, 1.0)
AMBIENT_ONLY = Options(ambient=True, diffuse=False, specular=False)
LOCAL_TERMS = Options(ambient=True, diffuse=True, specular=True)  # ambient, diffuse and specular


ROW_SPACING = 2.5  # between sphere centres, as SPHERE_X


def spheres_in_a_row(res, mats: list[Material], names: list[str], lights, ambient, options: Options) -> Scene:
    """Unit spheres left to right, ROW_SPACING apart on the x axis, the camera backed away along -Y until
    the row fits the slides' field of view as three spheres do at distance 10."""
    half = (len(mats) - 1) * ROW_SPACING / 2.0
    distance = 10.0 * max(1.0, (half + 1.0) / (SPHERE_X[-1] + 1.0))
    keys = [n.lower() for n in names]
    return Scene(
        camera=front_camera(res, distance),
        objects=[
            Object(name=n, material=k, center=(-half + i * ROW_SPACING, 0.0, 0.0))
            for i, (n, k) in enumerate(zip(names, keys, strict=True))
        ],
        materials=dict(zip(keys, mats, strict=True)),
        lights=lights,
        ambient=tuple(float(a) for a in ambient),
        options=options,
    )


def sphere_row(spec: SphereRow) -> Preset:
    """A preset of spheres side by side under its point light, as a reflection model declares it."""

    def build(res):
        options = Options(**{t: t in spec.terms for t in ("ambient", "diffuse", "specular")})
        mats = [Material(**m) for m in spec.materials]
        lights, ambient = [slide_light(spec.light, spec.light_at)], (spec.ambient,) * 3
        if not spec.names and len(mats) == len(SPHERE_NAMES):  # the slides' own layout
            return three_spheres(res, mats, lights, ambient, options)
        return spheres_in_a_row(res, mats, list(spec.names or SPHERE_NAMES), lights, ambient, options)

    return Preset(spec.name, spec.slide, spec.title, spec.summary, build)


def model_presets(name: str) -> tuple[Preset, ...]:
    return tuple(sphere_row(spec) for spec in reflection.MODELS[name].presets)


def _ambient(res):
    mats = [Material(ka=ka, kd=0.0, ks=0.0) for ka in (0.4, 0.8, 0.6)]
    return three_spheres(res, mats, [], (1.0, 1.0, 1.0), AMBIENT_ONLY)


def _rgb(res):
    mats = [
        Material(ka=0.4, kd=0.8, ks=0.7, n=n, Od=od, Os=WHITE)
        for od, n in (((0.0, 1.0, 0.0), 20.0), ((1.0, 0.0, 0.0), 5.0), ((0.0, 0.0, 1.0), 40.0))
    ]
    return three_spheres(res, mats, [slide_light((0.8, 0.8, 0.8))], (0.5, 0.5, 0.5), LOCAL_TERMS)


def _intrinsic(res):
    mats = [Material(ki=ki, ka=0.0, kd=0.0) for ki in (0.3, 0.9, 0.6)]
    return three_spheres(
        res, mats, [], (0.0,) * 3, Options(intrinsic=True, ambient=False, diffuse=False, specular=False)
    )


# F1: one light on the left, so the spheres are near, middling and far from it. With c1 = 0.2, c2 = 0,
# c3 = 0.06, q = c1 + c2 d + c3 d^2 stays below 1 over the near sphere's lit side (d <= 3.5: f_at is
# clamped to 1) and is well above 1 on the far one (d >= 7.2: f_at <= 0.3).
ATTENUATION_LIGHT = Light(name="Light", location=(-5.5, -2.0, 0.5), color=(1.0, 1.0, 1.0), c1=0.2, c2=0.0, c3=0.06)


def _attenuation(res):
    mats = [Material(ka=0.5, kd=0.8, ks=0.0) for _ in range(3)]
    options = Options(ambient=True, diffuse=True, specular=False, attenuation=True)
    return three_spheres(res, mats, [ATTENUATION_LIGHT], (0.2,) * 3, options)


# F2: spheres receding from depth 8 to 22, the fog ramping from none at Z_A = 8 to 0.9 at Z_B = 24.
FOG = Fog(enabled=True, z_a=8.0, z_b=24.0, s_a=0.0, s_b=0.9, color=(0.55, 0.6, 0.7))
RECEDING = ((-2.0, -2.0, 0.0), (0.5, 4.0, 0.0), (4.5, 12.0, 0.0))  # apart in the image too


def _fog(res, enabled=True):
    mats = _rgb(res).materials.values()
    fog = FOG if enabled else Fog(**{**FOG.__dict__, "enabled": False})
    return three_spheres(res, list(mats), [slide_light(0.8)], (0.5,) * 3, LOCAL_TERMS, centers=RECEDING, fog=fog)


# F3: the slides' point light and a warm spot from the upper left aimed at the centre sphere.
SPOT = Light(
    name="Spot",
    type="spot",
    location=(-3.0, -4.0, 3.0),
    direction=(3.0, 4.0, -3.0),
    color=(0.9, 0.75, 0.5),
    spot_angle=0.3,
    spot_exponent=4.0,
)


def _lights(res, point=True, spot=True):
    mats = [Material(ka=0.4, kd=0.5, ks=0.5, n=20.0) for _ in range(3)]
    lights = [slide_light(0.5)] * point + [SPOT] * spot
    return three_spheres(res, mats, lights, (0.3,) * 3, LOCAL_TERMS)


def _saturation(res, mode="clamp"):
    # T6's colours, softer highlights: a bright light pushes every lit channel past 1.
    mats = [
        Material(**{**m.__dict__, "n": n}) for m, n in zip(_rgb(res).materials.values(), (10.0, 5.0, 20.0), strict=True)
    ]
    return three_spheres(res, mats, [slide_light(2.5)], (0.8,) * 3, Options(saturation=mode))


# F4: one low-polygon sphere three times, so the shading model is all that differs.
LOW_POLY = (12, 6)  # 30 degree polygons: the highlight (n = 30) fits inside one


def _shading(res):
    mats = [Material(ka=0.3, kd=0.6, ks=0.7, n=30.0, shading=s) for s in ("flat", "gouraud", "per-pixel")]
    return three_spheres(res, mats, [slide_light(0.8)], (0.5,) * 3, LOCAL_TERMS, shape="mesh", tessellation=LOW_POLY)


# S16: spheres above a checkered ground, seen from above so their shadows show in the ray-traced paths.
GROUND = Material(ka=0.3, kd=0.8, ks=0.0, Od=(0.85, 0.85, 0.85), checker=1.0, Od2=(0.35, 0.35, 0.35))


def _shadows(res):
    colours = ((0.9, 0.3, 0.2), (0.3, 0.8, 0.3), (0.3, 0.4, 0.9))
    mats = [Material(ka=0.3, kd=0.6, ks=0.4, n=20.0, Od=c) for c in colours]
    desc = three_spheres(res, mats, [slide_light(1.0)], (0.4,) * 3, LOCAL_TERMS)
    desc.camera = look_at((0.0, -11.0, 4.5), (0.0, 0.0, -0.6), res)
    desc.materials["ground"] = GROUND
    desc.objects.append(Object(name="Ground", material="ground", shape="plane", center=(0.0, 0.0, -1.25), size=14.0))
    return desc


# F5 (S17-S18): Whitted's figure: a mirror, a glass and a diffuse sphere on the checkered ground. k_r,
# k_t and ior are what the ray tracers read; the local model (node path, reference) ignores them.
# Highlights stay at n = 40, the presets' largest: float32 rounding in the node path grows with n.
MIRROR = Material(ka=0.05, kd=0.05, ks=0.6, n=40.0, Od=(0.9, 0.9, 0.9), kr=0.85)
GLASS = Material(ka=0.02, kd=0.0, ks=0.7, n=40.0, Od=(1.0, 1.0, 1.0), kr=0.1, kt=0.85, ior=1.5)
MATTE = Material(ka=0.3, kd=0.7, ks=0.3, n=20.0, Od=(0.9, 0.3, 0.2))
WHITTED_LIGHT = Light(name="Light", location=(3.0, -5.0, 6.0), color=(1.0, 1.0, 1.0))


def _whitted(res):
    return Scene(
        camera=look_at((0.0, -9.0, 3.0), (0.0, 0.0, -0.4), res),
        objects=[
            Object(name="Mirror", material="mirror", center=(-2.3, 1.2, 0.0)),
            Object(name="Glass", material="glass", center=(0.2, -1.6, 0.0)),
            Object(name="Matte", material="matte", center=(2.4, 1.0, 0.0)),
            Object(name="Ground", material="ground", shape="plane", center=(0.0, 0.0, -1.0), size=16.0),
        ],
        materials={"mirror": MIRROR, "glass": GLASS, "matte": MATTE, "ground": GROUND},
        lights=[WHITTED_LIGHT],
        ambient=(0.3, 0.3, 0.3),
        options=LOCAL_TERMS,
    )


# F6 (S20): edges at every angle and scale: a black and white checker running to the ground's far edge
# against the black background, and two sphere outlines. The light sits at the camera, so no shadow is
# seen (S16) and every renderer shows the same local-model image: only the sampling differs.
def _antialias(res):
    eye = (0.0, -9.0, 1.2)
    ground = Material(ka=0.1, kd=0.9, ks=0.0, Od=(1.0, 1.0, 1.0), checker=1.0, Od2=(0.02, 0.02, 0.02))
    ball = Material(ka=0.1, kd=0.8, ks=0.5, n=40.0, Od=(0.95, 0.95, 0.95))
    return Scene(
        camera=look_at(eye, (0.0, 0.0, -0.2), res),
        objects=[
            Object(name="Near", material="ball", center=(-1.6, -3.0, -0.3), radius=0.7),
            Object(name="Far", material="ball", center=(1.8, 2.0, 0.0), radius=1.0),
            Object(name="Ground", material="ground", shape="plane", center=(0.0, 6.0, -1.0), size=24.0),
        ],
        materials={"ball": ball, "ground": ground},
        lights=[Light(name="Light", location=eye, color=(1.0, 1.0, 1.0))],
        ambient=(0.3, 0.3, 0.3),
        options=LOCAL_TERMS,
    )


def deck(scenes: tuple[Preset, ...]) -> dict[str, Preset]:
    """The slide deck: `scenes` in order, each reflection model's rows that name a place in it
    (SphereRow.deck_after) right after the scene they name, in registry order."""
    rows = [spec for m in reflection.MODELS.values() for spec in m.presets if spec.deck_after is not None]

    def following(name):
        for spec in rows:
            if spec.deck_after == name:
                yield sphere_row(spec)
                yield from following(spec.name)

    slides = {p.name: p for scene in scenes for p in (scene, *following(scene.name))}
    for spec in rows:
        if spec.name not in slides:
            raise ValueError(f"preset {spec.name!r}: its deck_after {spec.deck_after!r} is no scene of the deck")
    return slides


SLIDES = deck(  # the lecture's scenes, in its order: the slide deck (make demo); the models' rows join in
    (
        Preset("ambient", "T1", "Ambient", "T1: I = I_a k_a with I_a = 1, k_a = 0.4 / 0.8 / 0.6", _ambient),
        Preset(
            "rgb", "T6", "Colour", "T6: RGB, O_d green / red / blue, k_a 0.4, k_d 0.8, k_s 0.7, n = 20 / 5 / 40", _rgb
        ),
        Preset("intrinsic", "S2", "Intrinsic", "S2: each object its own intensity, k_i = 0.3 / 0.9 / 0.6", _intrinsic),
        Preset(
            "attenuation",
            "F1",
            "Light attenuation",
            "F1: f_at = min(1/(c1 + c2 d + c3 d^2), 1), c = 0.2, 0, 0.06: near sphere clamped at 1, far one 0.3",
            _attenuation,
        ),
        Preset("fog", "F2", "Depth fog", "F2: S from 0 at Z_A = 8 to 0.9 at Z_B = 24, I_B bluish grey", _fog),
        Preset(
            "fog-off",
            "F2",
            "No depth fog",
            "F2: the fog scene without atmospheric attenuation",
            lambda res: _fog(res, enabled=False),
        ),
        Preset("multi-light", "F3", "Point + spot", "F3: the point light and a spot light together", _lights),
        Preset("point-only", "F3", "Point light", "F3: the point light alone", lambda res: _lights(res, spot=False)),
        Preset(
            "spot-only",
            "F3",
            "Spot light",
            "F3: the spot light alone (Warn, p = 4, cone 0.3 rad)",
            lambda res: _lights(res, point=False),
        ),
        Preset(
            "saturation", "S11", "Saturation: clamp", "S11: I_L = 2.5 exceeds 1; each channel truncated", _saturation
        ),
        Preset(
            "saturation-normalize",
            "S11",
            "Saturation: normalise",
            "S11: I_L = 2.5 exceeds 1; the whole image divided by its maximum",
            lambda res: _saturation(res, "normalize"),
        ),
        Preset(
            "shading",
            "F4",
            "Flat / Gouraud / Phong",
            "F4: one 12 x 6 polygon sphere, shaded flat (S13), Gouraud (S14) and Phong (S15)",
            _shading,
        ),
        Preset(
            "shadows",
            "S16",
            "Spheres over a ground plane",
            "S16: three spheres above a checkered plane; the local model casts no shadow",
            _shadows,
        ),
        Preset(
            "whitted",
            "F5",
            "Mirror, glass and matte spheres",
            "F5: k_r = 0.85 mirror, k_t = 0.85 glass of ior 1.5, a matte sphere, checkered ground (S17-S18)",
            _whitted,
            cycles_rmse=0.04,  # mirror, glass and glossy on one sphere: 0.02 takes 5x the samples (docs/cycles.md)
        ),
        Preset(
            "antialias",
            "F6",
            "Edges to anti-alias",
            "F6: a black and white checker to the horizon and sphere outlines; light at the eye, no shadows (S20)",
            _antialias,
        ),
    )
)


def _ladder() -> SphereRow:
    """One sphere per model of the ladder (reflection.ladder), left to right, named by its short header: the
    first at its width parameter's default, each other at the width the closed-form maps give for that.
    The summary states what that width is as each lobe's half-maximum at normal incidence
    (lobes.half_maximum): the maps match it for the Phong family, not quite for the microfacet lobes."""
    ladder = [reflection.MODELS[name] for name in reflection.ladder()]
    first = ladder[0]
    start = next(p.default for p in first.params if p.key == first.width.param)
    steps = [(first, start)] + [(m, reflection.closed_form(first.name, start, m.name)) for m in ladder[1:]]
    halves = (half_maximum(Lobe(m.name, {**{p.key: p.default for p in m.params}, m.width.param: w})) for m, w in steps)
    return SphereRow(
        "model-ladder",
        "S5-S6; Blinn 1977; Walter et al. 2007",
        "Specular models at the closed-form maps' width",
        " -> ".join(m.width.header for m in ladder)
        + f" at the closed-form maps' width of {first.width.header} {first.width.param} = {start:g}; half-maximum"
        " at normal incidence " + ", ".join(f"{math.degrees(h):.1f}°" for h in halves),
        tuple({"ka": 0.2, "kd": 0.3, "ks": 0.3, "specular": m.name, m.width.param: w} for m, w in steps),
        names=tuple(m.width.header for m in ladder),
    )


@cache
def _phong_vs_principled() -> SphereRow:
    """T4's three spheres, each followed by its Principled twin fitted in image space (core/convert.py),
    computed on the first build: the fit takes seconds."""
    from . import convert  # imported when first built: the fit is the converter's

    t4 = reflection.MODELS[convert.PHONG].presets[0]
    scene = PRESETS[convert.SOURCE_PRESET].scene(convert.RESOLUTION)
    twins = [convert.to_principled(Material(**m), scene).fitted.material.to_dict() for m in t4.materials]
    return SphereRow(
        "phong-vs-principled",
        "T4; Walter et al. 2007",
        "T4 beside its Principled twins",
        "",
        tuple(m for pair in zip(t4.materials, twins, strict=True) for m in pair),
        names=tuple(f"{name} {kind}" for name in SPHERE_NAMES for kind in ("Phong", "Principled")),
    )


PHONG_VS_PRINCIPLED = Preset(
    "phong-vs-principled",
    "T4; Walter et al. 2007",
    "T4 beside its Principled twins",
    "T4's Phong spheres (n 20 / 5 / 40), each followed by its Principled BSDF fitted in image space",
    lambda res: sphere_row(_phong_vs_principled()).build(res),
)


# Then the scenes each further reflection model declares in its own file (core/reflection), and the
# comparisons of several models.
PRESETS: dict[str, Preset] = {
    **SLIDES,
    **{p.name: p for m in reflection.MODELS.values() for p in model_presets(m.name) if p.name not in SLIDES},
    "model-ladder": sphere_row(_ladder()),
    "phong-vs-principled": PHONG_VS_PRINCIPLED,
}


def get(name: str) -> Preset:
    """The preset called `name`; KeyError names the known ones."""
    try:
        return PRESETS[name]
    except KeyError:
        raise KeyError(f"unknown preset {name!r}; known: {', '.join(PRESETS)}") from None
