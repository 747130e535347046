"""Mitsuba 3 beside the numpy reference (renderers/mitsuba.py, docs/mitsuba.md): `mitsuba-direct`, the local
terms from Mitsuba's camera, shapes, lights and BSDFs (Lambert its `diffuse`, every other model a BSDF in
Python), agrees with the reference within the float32 bound of docs/conventions.md ("Mitsuba direct").

Skipped where Mitsuba is not installed (an optional extra): `make test-mitsuba` installs it and runs these.
The refusal without the extra runs everywhere.
"""

import os
import subprocess
import sys
from dataclasses import replace
from pathlib import Path
from unittest import mock

import numpy as np
import pytest

from illumination_lab.core import energy, illumination, presets, reference, reflection, vectors
from illumination_lab.core.camera import view_vectors
from illumination_lab.core.interval import Interval
from illumination_lab.core.reflection import principled_tables
from illumination_lab.core.reflection.directions import Directions
from illumination_lab.core.scene import with_setting
from illumination_lab.renderers import mitsuba as mitsuba_path
from illumination_lab.renderers.registry import MITSUBA_INSTALL, RENDERERS, mitsuba_direct_limits, mitsuba_missing

ROOT = Path(__file__).resolve().parents[1]
SIZE = (128, 64)
EPS = 2.0**-15  # the float32 direction error of N, L and V, in radians: docs/conventions.md, "Mitsuba direct"
EDGE_PIXELS = 1  # pixel centres within float32's reach of a silhouette: the same derivation
DP = 2.0**-15  # the float32 error of a hit point, in scene units: the same derivation

installed = pytest.mark.skipif(
    mitsuba_missing() is not None, reason="Mitsuba is not installed (an optional extra): `make test-mitsuba`"
)


def with_light(desc, **changes):
    return replace(desc, lights=[replace(desc.lights[0], **changes)])


def scenes():
    yield from (presets.PRESETS[name].scene(SIZE) for name in ("diffuse-kd", "phong-n", "rgb", "multi-light"))
    yield from (presets.PRESETS[name].scene(SIZE) for name in ("attenuation", "fog", "saturation-normalize", "shadows"))
    phong = presets.PRESETS["phong-n"].scene(SIZE)
    yield with_light(phong, type="directional", direction=(-0.4, 0.6, -0.7))
    at_centre = tuple(np.subtract(phong.objects[1].center, phong.lights[0].location))  # the cone's edge crosses it
    yield with_light(phong, type="spot", direction=at_centre, spot_angle=0.25, spot_exponent=3.0)
    yield replace(phong, camera=replace(phong.camera, type="ORTHO", ortho_scale=9.0))
    yield presets.PRESETS["blinn-vs-phong"].scene(SIZE)
    yield from (with_setting(phong, "*", "specular", model) for model in ("phong-normalized", "blinn-phong-normalized"))
    yield from (with_setting(phong, "*", "specular", model) for model in SPECULAR)
    yield with_setting(with_setting(phong, "*", "specular", "toon-glossy"), "*", "glossy_toon_smooth", 0.05)
    matte = with_setting(phong, "*", "ks", 0.0)  # the diffuse term alone, so that its own bound shows
    yield from (with_setting(matte, "*", "diffuse", model) for model in DIFFUSE)
    yield with_setting(with_setting(matte, "*", "diffuse", "toon-diffuse"), "*", "diffuse_toon_smooth", 0.15)
    yield from (presets.PRESETS[name].scene(SIZE) for name in ("principled", "principled-ggx"))
    yield from (with_setting(presets.PRESETS["shading"].scene(SIZE), "*", "shading", s) for s in ("flat", "per-pixel"))


SPECULAR = ("beckmann", "ggx", "ward", "ward-1992")  # at their defaults; the toons with a ramp (their bound)
DIFFUSE = ("oren-nayar", "oren-nayar-cycles")
NAMES = [
    "diffuse-kd",
    "phong-n",
    "rgb",
    "multi-light",
    "attenuation",
    "fog",
    "normalize",
    "checker",
    "sun",
    "spot",
    "ortho",
    "blinn-vs-phong",
    "phong-normalized",
    "blinn-normalized",
    *SPECULAR,
    "toon-glossy",
    *DIFFUSE,
    "toon-diffuse",
    "principled",
    "principled-ggx",
    "shading-flat",
    "shading-per-pixel",
]


# The specular lobe's peak times its rate of change with the directions, in EPS (conventions.md): (R.V)^n 4n;
# (N.H)^n n (1 + 2 / h), h the least |L + V| lit and seen (H = (L + V) / |L + V| moves by 2 EPS / h); the
# normalised lobes' factor (n + 2) / 2 or (n + 8) / 8, and their N.L: + 2. Other models: `interval_error`.
RATES = {
    "phong": lambda n, h: 4.0 * n,
    "blinn-phong": lambda n, h: n * (1.0 + 2.0 / h),
    "phong-normalized": lambda n, h: (n + 2.0) / 2.0 * (4.0 * n + 2.0),
    "blinn-phong-normalized": lambda n, h: (n + 8.0) / 8.0 * (n * (1.0 + 2.0 / h) + 2.0),
}


def interval_error(desc, light, m, term: str, pixels) -> np.ndarray:
    """How far `m`'s term (its colour included) may move at each of `pixels` (a mask of the image) when N, L
    and V each move by up to EPS per component: half the width of the model's numpy on intervals
    (core/interval.py, which adds its own float32 rounding too), for the models without a closed-form rate
    (conventions.md). 0 where N.L or N.V lies below 0 however they move: the term is 0 there in both."""
    g = reference.geometry(desc)
    P, N = g["P"][pixels], g["N"][pixels]
    L, _ = illumination.light_vector(light, P)
    V = view_vectors(desc.camera, P)[0]
    NLV = [Interval.around(np.asarray(x, float), absolute=EPS) for x in (N, L, V)]
    cosines = Directions(*NLV)
    on = (cosines.NL.hi[:, 0] > 0.0) & (cosines.NV.hi[:, 0] > 0.0)
    d = Directions(*(x[on] for x in NLV))
    colour = energy.term_colours(m)[term]
    # the Principled tables are the same numbers in both: read exactly, not widened as Cycles' own may lie
    with mock.patch.dict(principled_tables.DEVIATION, dict.fromkeys(principled_tables.DEVIATION, 0.0)):
        value = reflection.MODELS[getattr(m, term)].numpy(d, np.asarray(colour, float), m.params)
    error = np.zeros(len(P))
    error[on] = np.max(value.hi - value.lo, axis=-1) / 2.0
    return error


def least_half_sum(desc, light) -> float:
    """The least |L + V| over the points the camera sees lit by `light` (from the reference's geometry)."""
    g = reference.geometry(desc)
    P, N = g["P"][g["index"] >= 0], g["N"][g["index"] >= 0]
    L, _ = illumination.light_vector(light, P)
    lit = np.sum(N * L, axis=-1) > 0.0
    return float(np.linalg.norm(L + view_vectors(desc.camera, P)[0], axis=-1)[lit].min(initial=2.0))


def term_error(desc, light, m, term: str, extra: float, h: float, pixels):
    """A term's error per unit light at `pixels`: its colour times its rate and `extra`, times EPS, for
    Lambert and the Phong family; `interval_error` and the colour times `extra` for the rest."""
    colour, model = (m.kd * max(*m.Od, *m.Od2), m.ks * max(m.Os))[term == "specular"], getattr(m, term)
    if model == "lambert":
        return colour * (2.0 + extra) * EPS
    if model in RATES:
        return colour * (RATES[model](m.params["n"], h) + extra) * EPS
    return interval_error(desc, light, m, term, pixels) + colour * extra * EPS


def mesh_pixels(desc):
    """Per pixel, for the polygon meshes (conventions.md, "Mitsuba direct", meshes): the direction error of
    the normal (EPS, or per pixel (S15) EPS plus the interpolated normal's move when Mitsuba's barycentrics
    are those of a point DP away), and the pixels the float32 bound does not hold (`unbounded`): a flat
    mesh's within DP of a triangle's edge (either face's value), a per-pixel one's where the interpolated
    normal may face away from the viewer (the reference shades with it, a BSDF is 0 there)."""
    g = reference.geometry(desc)
    eps, unbounded = np.full(g["index"].shape, EPS), np.zeros(g["index"].shape, bool)
    for k, ob in enumerate(desc.objects):
        on = g["index"] == k
        if ob.shape != "mesh" or not on.any():
            continue
        poly = reference.polygon_mesh(ob)
        tris = poly.triangles[0][g["tri"][on]]
        corner = poly.verts[tris]  # (n, 3 corners, 3)
        opposite = [np.linalg.norm(corner[:, (i + 2) % 3] - corner[:, (i + 1) % 3], axis=-1) for i in range(3)]
        area2 = np.linalg.norm(np.cross(corner[:, 1] - corner[:, 0], corner[:, 2] - corner[:, 0]), axis=-1)
        height = np.stack([area2 / e for e in opposite], axis=-1)  # each corner's altitude
        uv = g["uv"][on]
        w = np.stack([1.0 - uv[:, 0] - uv[:, 1], uv[:, 0], uv[:, 1]], axis=-1)
        if desc.materials[ob.material].shading == "flat":
            unbounded[on] = np.min(w * height, axis=-1) <= DP
            continue
        n = poly.vertex_normals[tris]
        m = np.sum(w[..., None] * n, axis=1)
        moved = sum(np.linalg.norm(n[:, i] - n[:, 0], axis=-1) / height[:, i] for i in (1, 2))
        eps[on] = EPS + DP * moved / np.linalg.norm(m, axis=-1)
        V = view_vectors(desc.camera, g["P"][on])[0]
        unbounded[on] = np.sum(vectors.normalize(m) * V, axis=-1) <= eps[on] + EPS
    return eps, unbounded


def bound(desc, ref) -> np.ndarray:
    """docs/conventions.md, "Mitsuba direct", per pixel: per light, each term's colour times its rate of
    change with the directions (N.L: 2, the specular lobe's RATES or `interval_error`, Warn's (-L.D)^p: p,
    f_at: 2, each times EPS); fog's ramp moved by the depth's error; normalising by the peak doubles the
    error over the peak."""
    index = reference.geometry(desc)["index"]
    eps = mesh_pixels(desc)[0] / EPS  # the directions' error in EPS: 1 but on a per-pixel mesh
    total = np.full(index.shape, 2.0**-20)  # the pixel's sums and products, at most 16 roundings of values <= 4
    for light in desc.lights:
        extra = 2.0 * desc.options.attenuation + (light.spot_exponent if light.type == "spot" else 0.0)
        h = least_half_sum(desc, light)
        for k, ob in enumerate(desc.objects):
            m, pixels = desc.materials[ob.material], index == k
            closed = all(getattr(m, t) in ("lambert", *RATES) for t in reflection.TERMS)
            assert ob.shape != "mesh" or closed, "a mesh's bound here takes the closed-form rates only"
            terms = (term_error(desc, light, m, term, extra, h, pixels) for term in reflection.TERMS)
            total[pixels] += max(light.color) * sum(terms) * eps[pixels]
    if desc.fog.enabled:
        total += EPS / max(desc.fog.z_b - desc.fog.z_a, 1e-6)
    return 2.0 * total / float(ref[..., :3].max()) if desc.options.saturation == "normalize" else total


def agreement(image, desc):
    """(largest difference where both cover the pixel over its bound, pixels covered by one only), leaving
    out a mesh's pixels the bound does not hold (`mesh_pixels`), under 1 % of the image."""
    ref = reference.render(desc)
    a, b = image[..., 3] > 0, ref[..., 3] > 0
    unbounded = mesh_pixels(desc)[1]
    assert (a & b).sum() > 0.1 * a.size, "the scene shows too little to compare"
    assert unbounded.mean() < 0.01, unbounded.sum()
    both = a & b & ~unbounded
    error = np.abs(image[both, :3] - ref[both, :3]).max(axis=-1)
    return float(np.max(error / bound(desc, ref)[both])), int((a != b).sum())


@installed
@pytest.mark.mitsuba
@pytest.mark.parametrize("desc", list(scenes()), ids=NAMES)
def test_mitsuba_direct_is_the_reference_within_float32(desc):
    result = RENDERERS["mitsuba-direct"].run(desc)
    assert result.settings["variant"] == mitsuba_path.LLVM or mitsuba_path.libllvm() is None
    worst, edges = agreement(result.rgba, desc)
    assert worst <= 1.0 and edges <= EDGE_PIXELS, (worst, edges)


@installed
@pytest.mark.mitsuba
def test_the_scalar_variant_renders_the_same():
    desc = presets.PRESETS["phong-n"].scene((32, 16))
    worst, edges = agreement(mitsuba_path.render_direct(desc, variant=mitsuba_path.SCALAR).rgba, desc)
    assert worst <= 1.0 and edges <= EDGE_PIXELS, (worst, edges)


@installed
@pytest.mark.mitsuba
def test_what_mitsuba_direct_cannot_express_is_refused_before_any_work():
    desc = presets.PRESETS["shading"].scene(SIZE)
    why = RENDERERS["mitsuba-direct"].cannot_render(desc)
    assert why == "materials['centre'] is Gouraud shaded (S14): a BSDF is 0 at the vertices facing away (N.V < 0)"
    checkered = with_setting(with_setting(desc, "*", "shading", "flat"), "centre", "checker", 1.0)
    assert RENDERERS["mitsuba-direct"].cannot_render(checkered) == (
        "objects[1] is a mesh with a checker: Mitsuba here checkers planes only"
    )


def test_without_the_extra_a_mitsuba_renderer_refuses_in_one_line(tmp_path):
    hide = "import sys, runpy; sys.modules['mitsuba'] = None; sys.argv[0] = 'render.py'; "
    hide += "runpy.run_path('samples/render.py', run_name='__main__')"
    out = tmp_path / "x.exr"
    args = ["--preset", "diffuse-kd", "--renderer", "mitsuba-direct", "--size", "32", "16", "--out", str(out)]
    done = subprocess.run(
        [sys.executable, "-c", hide, *args], cwd=ROOT, capture_output=True, text=True, env=os.environ, timeout=120
    )
    assert done.returncode == 2 and not out.exists() and not list(tmp_path.iterdir()), done.stderr
    assert done.stderr.count("\n") == 1 and MITSUBA_INSTALL in done.stderr, done.stderr


EXPRESSIBLE = [name for name, p in presets.PRESETS.items() if mitsuba_direct_limits(p.scene(SIZE)) is None]


@installed
@pytest.mark.mitsuba
@pytest.mark.parametrize("name", EXPRESSIBLE)
def test_every_preset_mitsuba_direct_expresses_is_the_reference(name):
    desc = presets.PRESETS[name].scene(SIZE)
    worst, edges = agreement(RENDERERS["mitsuba-direct"].run(desc).rgba, desc)
    assert worst <= 1.0 and edges <= EDGE_PIXELS, (worst, edges)
