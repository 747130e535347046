"""core/convert.py: the slides' T4 and T5 materials and Blender 2.7x's hardness 1-511 to the Principled BSDF
and back, fitted in image space: the closed forms as the papers write them, the fit never worse than the
closed form, the residuals those of the reference renderer's own images, and bad input refused."""

import csv
import math
from pathlib import Path

import numpy as np
import pytest

from illumination_lab.core import convert, metrics, presets, reference, reflection
from illumination_lab.core.scene import Material

T4 = [Material(**m) for m in reflection.MODELS["phong"].presets[0].materials]
T5 = [Material(**m) for m in reflection.MODELS["phong"].presets[1].materials]
HARDNESS = (1, 10, 50, 100, 511)
ROOT = Path(__file__).resolve().parents[1]
SCENE = presets.get(convert.SOURCE_PRESET).scene(convert.RESOLUTION)


def walter_roughness(n_blinn: float) -> float:
    """Walter et al. 2007 (eq. 4 of section 5.2): alpha_b = sqrt(2 / (alpha_p + 2)); Blender's Roughness
    r = sqrt(alpha)."""
    return math.sqrt(math.sqrt(2.0 / (n_blinn + 2.0)))


def phong_to_blinn(n: float) -> float:
    """(R.V)^n at half maximum, cos(delta) = 2^(-1/n), is (N.H)^n' at the half angle: cos(delta / 2)^n' = 1/2."""
    return math.log(0.5) / math.log(math.cos(0.5 * math.acos(2.0 ** (-1.0 / n))))


@pytest.mark.parametrize("m", T4 + T5, ids=lambda m: f"ks{m.ks:g}-n{m.n:g}")
def test_slides_materials_fit_no_worse_than_closed_form(m):
    c = convert.to_principled(m, SCENE)
    assert c.closed.params["roughness"] == pytest.approx(walter_roughness(phong_to_blinn(m.n)), rel=1e-9)
    assert c.closed.params["base_color"] == pytest.approx((m.kd,) * 3)
    assert c.fitted.rmse <= c.closed.rmse


@pytest.mark.parametrize("h", HARDNESS)
def test_hardness_fit_no_worse_than_closed_form(h):
    c = convert.to_principled(convert.Legacy(h), SCENE)
    assert c.closed.params["roughness"] == pytest.approx(walter_roughness(h), rel=1e-9)
    assert c.fitted.rmse <= c.closed.rmse
    for r in (c.closed, c.fitted):
        assert 0.0 < r.rmse <= r.max_abs and 0.0 < r.flip < 1.0


def blender_spec(inp: float, hard: int) -> float:
    """Blender 2.79's shadeoutput.c spec(): inp^hard by repeated squaring, with its guards."""
    if inp >= 1.0:
        return 1.0
    if inp <= 0.0:
        return 0.0
    b1 = max(inp * inp, 0.01)
    if not hard & 1:
        inp = 1.0
    for bit in (2, 4, 8, 16):
        if hard & bit:
            inp *= b1
        b1 *= b1
    b1 = 0.0 if b1 < 0.001 else b1
    for bit in (32, 64):
        if hard & bit:
            inp *= b1
        b1 *= b1
    if hard & 128:
        inp *= b1
    b1 = 0.0 if b1 < 0.001 else b1
    if hard & 256:
        b1 *= b1
        inp *= b1
    return inp


@pytest.mark.parametrize("h", HARDNESS)
def test_legacy_specular_is_blender_279s_cooktorr(h):
    """The source image against CookTorr_Spec written again from Blender 2.79's C, pixel by pixel."""
    s = convert.sphere(SCENE)
    src = convert.Legacy(h, intensity=0.7, colour=(0.0, 0.0, 0.0))
    got = convert.legacy_intensity(s, src)[:, 0]
    (light,) = s.scene.lights
    for i in range(0, len(s.P), 37):
        N, V = s.N[i], s.V[i]
        L = np.asarray(light.location) - s.P[i]
        L /= np.linalg.norm(L)
        H = (L + V) / np.linalg.norm(L + V)
        nh, nv = float(N @ H), max(float(N @ V), 0.0)
        want = 0.0 if nh < 0.0 or N @ L <= 0.0 else blender_spec(nh, h) / (0.1 + nv) * 0.7 * light.color[0]
        assert got[i] == pytest.approx(want, rel=1e-9, abs=guards(h) * 0.7 * light.color[0] / 0.1)


def guards(h: int) -> float:
    """How far spec()'s guards move inp^h: (N.H)^2 floored at 0.01 raises a value below 0.1^h to at most
    0.1^h; b1 = (N.H)^32 zeroed below 0.001 (h >= 32) drops a value below 0.001^(h / 32), and b1 =
    (N.H)^128 zeroed (h >= 256) one below 0.001^(h / 128)."""
    return max(0.1**h, 0.001 ** (h / 32.0) if h >= 32 else 0.0, 0.001 ** (h / 128.0) if h >= 256 else 0.0)


def test_residuals_are_the_reference_renderers():
    """The fit's figures are those of the reference renderer's images of T4's centre sphere, rendered once
    as the slide and once with its twin (to float32 rounding, 6e-8 on values in [0, 1])."""
    c = convert.to_principled(T4[1], SCENE)
    scene = presets.get("phong-n").scene(convert.RESOLUTION)
    images = []
    for m in (T4[1], c.fitted.material):
        scene.materials["centre"] = m
        images.append(reference.render(scene))
    mask = reference.geometry(scene)["index"] == 1
    e = metrics.errors(images[0], images[1], mask)
    assert e["rmse"] == pytest.approx(c.fitted.rmse, abs=1e-6)
    assert e["max_abs"] == pytest.approx(c.fitted.max_abs, abs=1e-6)


@pytest.mark.parametrize("metallic", (0.0, 0.5, 1.0))
def test_principled_to_slides_no_worse_than_closed_form(metallic):
    row = reflection.MODELS["principled"].presets[0]
    m = Material(**{**row.materials[0], "metallic": metallic})
    c = convert.to_slides(m, SCENE)
    alpha = m.roughness**2
    n_blinn = 2.0 / alpha**2 - 2.0  # Walter's inverse
    assert phong_to_blinn(c.closed.params["n"]) == pytest.approx(n_blinn, rel=1e-6)
    assert c.fitted.rmse <= c.closed.rmse
    assert c.fitted.material.specular == "phong" and c.fitted.material.Od == m.Od


def test_nelder_mead_finds_a_bowls_bottom():
    best = convert.nelder_mead(lambda x: float(np.sum((x - (0.3, 0.7)) ** 2)), np.array([0.9, 0.1]))
    assert best == pytest.approx((0.3, 0.7), abs=1e-4)


@pytest.mark.parametrize("h", (0, 600, 50.5))
def test_hardness_outside_blenders_range_is_refused(h):
    with pytest.raises(ValueError, match="hardness"):
        convert.Legacy(h)


def test_a_material_without_principled_is_refused():
    with pytest.raises(ValueError, match="not a Principled BSDF"):
        convert.to_slides(T4[0], SCENE)


def test_phong_vs_principled_preset():
    """T4's spheres each followed by its fitted twin, out of the slide deck."""
    desc = presets.get("phong-vs-principled").scene((96, 24))
    mats = [desc.materials[o.material] for o in desc.objects]
    assert [m.specular for m in mats] == ["phong", "principled"] * 3
    for source, twin in zip(mats[::2], mats[1::2], strict=True):
        assert twin.to_dict() == convert.to_principled(source, SCENE).fitted.material.to_dict()
    assert "phong-vs-principled" not in presets.SLIDES


def test_any_specular_model_with_a_width_converts_and_one_without_is_refused():
    ggx = Material(ka=0.4, kd=0.4, ks=0.8, specular="ggx", roughness=0.3)
    c = convert.to_principled(ggx, SCENE)
    assert c.source["roughness"] == 0.3 and c.fitted.rmse <= c.closed.rmse
    with pytest.raises(ValueError, match="no slides' model with a width"):
        convert.to_principled(Material(ks=0.8, specular=convert.PRINCIPLED), SCENE)


def test_the_docs_chart_is_the_converters():
    """docs/conversion.csv (samples/convert.py chart): hardness 1-511 log-spaced, and its ends recomputed
    now give the same numbers (the CSV holds each float's repr: the same float64 arithmetic, exact). Under numpy 2
    the shading rounds differently in the last bits (up to 8e-14 of a pixel's value at h = 511, bpy 5.3's
    venv): there the roughnesses are still exact, the RMSEs are not asked to be."""
    rows = list(csv.DictReader((ROOT / "docs" / "conversion.csv").open()))
    assert [int(r["hardness"]) for r in rows] == sorted({round(float(h)) for h in np.geomspace(1, 511, 20)})
    assert (ROOT / "docs" / "conversion.png").stat().st_size > 0
    rmse = []
    for r in (rows[0], rows[-1]):
        c = convert.to_principled(convert.Legacy(int(r["hardness"])), SCENE)
        for name, result in (("closed", c.closed), ("fitted", c.fitted)):
            assert float(r[f"{name}_roughness"]) == result.params["roughness"]
            rmse.append((float(r[f"{name}_rmse"]), result.rmse))
    if int(np.__version__.split(".")[0]) >= 2:
        pytest.skip(f"the chart's RMSEs are numpy 1's float64 arithmetic, not numpy {np.__version__}'s")
    assert all(chart == now for chart, now in rmse), rmse
