"""The renderers sheet (sheets/plans.py renderer_pair, docs/sheets.md): its rows are the deck's presets
both renderers render, in the deck's order, the others named with their reasons; each row says whether
the two compute the same expectation, from the reflection models' counterparts; its default pair is
refused in one line where Mitsuba's path tracer is not there."""

import math
import sys
from dataclasses import replace

import pytest

import sheets
from illumination_lab.core import metrics, presets
from illumination_lab.core.scene import with_setting
from illumination_lab.renderers import cycles_settings
from illumination_lab.renderers.registry import MITSUBA_INSTALL, RENDERERS, Renderer, mitsuba_missing
from illumination_lab.sheets import plans

SIZE = (64, 32)
LOCAL = [plans.Column("cycles-matched", (("spp", 1),)), plans.Column("mitsuba-direct")]  # both: the centre


def no_planes(desc):
    """A renderer's limits for the test: no plane (the deck's grounds: shadows, whitted, antialias)."""
    return "planes refused" if any(ob.shape == "plane" for ob in desc.objects) else None


def test_rows_are_the_deck_presets_both_render_in_order_the_others_named(monkeypatch):
    refusing = replace(RENDERERS["mitsuba-direct"], cannot_render=no_planes)
    monkeypatch.setitem(RENDERERS, "mitsuba-direct", refusing)
    plan = plans.renderer_pair(list(presets.SLIDES), SIZE, LOCAL)
    grounded = {"shadows", "whitted", "antialias"}  # the deck's scenes over a ground (S16, F5, F6)
    assert [r.id for r in plan.rows] == [name for name in presets.SLIDES if name not in grounded]
    left = plan.notes[-1]
    assert left.startswith("Left out")
    assert all(f"{n} (mitsuba-direct: planes refused)" in left for n in grounded)
    assert plan.width == 2 and plan.differences() == ((0, 1),)
    noisy = plans.Column("cycles-matched")  # stopped by noise
    whitted = plans.renderer_pair(["whitted"], SIZE, [noisy, plans.Column("reference")])
    stated = presets.get("whitted").cycles_rmse
    assert whitted.cell(0, 0)[1].options == (("rmse", stated),)  # at its stated RMSE
    with pytest.raises(ValueError, match="no preset that both"):
        plans.renderer_pair(sorted(grounded), SIZE, LOCAL)
    for columns in (LOCAL[:1], [*LOCAL, plans.Column("reference")], [LOCAL[0], plans.Column("eevee")]):
        with pytest.raises(ValueError, match="compares two of"):
            plans.renderer_pair(["phong-n"], SIZE, columns)


def alpha(n: float) -> float:
    """The Beckmann alpha Cycles' Glossy BSDF gets for Phong's (R.V)^n, derived here from the highlight's
    half-maximum (core/reflection/translate.py's docstring): (R.V)^n halves at cos(delta) = 2^(-1/n) and
    (N.H)^n' at delta / 2, so n' = -2 ln 2 / ln((1 + 2^(-1/n)) / 2); Walter et al. 2007: alpha =
    sqrt(2 / (n' + 2))."""
    blinn = -2.0 * math.log(2.0) / math.log((1.0 + 2.0 ** (-1.0 / n)) / 2.0)
    return math.sqrt(2.0 / (blinn + 2.0))


def test_each_row_says_whether_the_pair_computes_the_same_image_from_the_models():
    pair = tuple(LOCAL)
    same, why = plans.expectation(presets.get("diffuse-kd").scene(SIZE), pair, (5, 0))
    assert same and why == "same BRDF: differences are noise"  # Lambert: Cycles' Diffuse BSDF is its BRDF
    same, why = plans.expectation(presets.get("phong-n").scene(SIZE), pair, (5, 0))  # T4: n = 20, 5, 40
    assert not same and why.startswith("differs by design: phong (n 20; n 5; n 40): cycles-matched")
    assert f"approximates it by beckmann alpha {alpha(20.0):.3g}; " in why
    assert all(f"beckmann alpha {alpha(n):.3g}" in why for n in (20.0, 5.0, 40.0))
    assert why.endswith("mitsuba-direct renders it exactly")
    unlit = presets.get("phong-n").scene(SIZE)
    unlit.options.specular = False  # Phong's term off: only Lambert left
    assert plans.expectation(unlit, pair, (5, 0))[0]
    # Oren-Nayar as Cycles computes it: its closure is Blender 5.0's (Counterpart.blender)
    cycles_on = with_setting(presets.get("diffuse-kd").scene(SIZE), "*", "diffuse", "oren-nayar-cycles")
    with_reference = (pair[0], plans.Column("reference"))
    assert plans.expectation(cycles_on, with_reference, (5, 0))[0]
    same, why = plans.expectation(cycles_on, with_reference, (4, 2))
    assert not same and "oren-nayar-cycles" in why and "reference renders it exactly" in why
    matte = presets.get("diffuse-kd").scene(SIZE)
    same, why = plans.expectation(matte, (plans.Column("cycles"), pair[1]), (5, 0))
    assert not same and "cycles computes path tracing" in why  # the same BRDF, not the same light transport
    same, why = plans.expectation(matte, (plans.Column("cycles-matched"), pair[1]), (5, 0))  # by noise
    assert not same and why.endswith("pixel is its area, mitsuba-direct's its centre")


def test_the_sheet_states_each_row_and_lists_the_rows_left_out(monkeypatch):
    refusing = replace(RENDERERS["mitsuba-direct"], cannot_render=no_planes)
    monkeypatch.setitem(RENDERERS, "mitsuba-direct", refusing)
    plan = plans.renderer_pair(["diffuse-kd", "phong-n", "shadows"], SIZE, LOCAL, (5, 0))
    assert [(r.id, r.varying) for r in plan.rows] == [
        ("diffuse-kd", "same BRDF: differences are noise"),
        ("phong-n", "differs by design"),
    ]
    assert plan.notes[0] == f"phong-n: {plan.rows[1].expectation}." and plan.notes[1].startswith("Left out")


def hide_mitsuba(monkeypatch):
    monkeypatch.setitem(sys.modules, "mitsuba", None)  # find_spec raises for it: as if not installed
    assert mitsuba_missing() == MITSUBA_INSTALL


def test_the_default_pair_is_refused_in_one_line_without_mitsuba(monkeypatch, tmp_path, capsys):
    hide_mitsuba(monkeypatch)
    monkeypatch.delitem(RENDERERS, "mitsuba", raising=False)
    with pytest.raises(ValueError, match="`mitsuba`"):
        plans.default_renderers("renderers", RENDERERS)
    path_tracer = Renderer("mitsuba", "Mitsuba 3 path tracing", RENDERERS["mitsuba-direct"].run, False)
    monkeypatch.setitem(RENDERERS, "mitsuba", path_tracer)
    with pytest.raises(ValueError, match="make mitsuba"):
        plans.default_renderers("renderers", RENDERERS)
    with pytest.raises(SystemExit) as done:
        sheets.main(["renderers", "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert done.value.code == 2 and err.count("\n") == 1 and "`make mitsuba`" in err, err
    assert not (tmp_path / "out").exists()


installed = pytest.mark.skipif(
    mitsuba_missing() is not None, reason="Mitsuba is not installed (an optional extra): `make test-mitsuba`"
)


@installed
@pytest.mark.mitsuba
def test_mitsuba_direct_leaves_out_the_gouraud_sphere_and_keeps_every_model():
    plan = plans.renderer_pair(["phong-n", "shading", "ggx-vs-beckmann"], SIZE, LOCAL, (5, 0))
    assert [r.id for r in plan.rows] == ["phong-n", "ggx-vs-beckmann"]  # every model has its Mitsuba BSDF
    left = plan.notes[-1]  # F4's Gouraud sphere: mitsuba-direct shades points, S14 vertices
    assert "shading (mitsuba-direct: materials['centre'] is Gouraud shaded" in left and "ggx-vs-beckmann" not in left


@installed
@pytest.mark.mitsuba
def test_rows_of_the_same_brdf_differ_by_noise_alone_and_the_phong_row_by_more(bpy):
    # Each cell stops by noise at T against its own expectation, within 1.25 T of it (docs/conventions.md,
    # "Cells stopped by noise"); two independent renders of one expectation then differ by at most
    # sqrt(2) x 1.25 T RMSE. Phong's closest Beckmann lobe is no noise: its row differs by more.
    bound = math.sqrt(2.0) * 1.25 * cycles_settings.TARGET_RMSE
    pair = [plans.Column("cycles"), plans.Column("mitsuba")]
    plan = plans.renderer_pair(["diffuse-kd", "attenuation", "phong-n"], (96, 48), pair, (5, 0))
    found = {}
    for r, row in enumerate(plan.rows):
        cells = [plan.cell(r, c) for c in range(2)]
        a, b = (RENDERERS[col.renderer].run(scene, **dict(col.options)).rgba for scene, col, _ in cells)
        found[row.id] = (row.varying, metrics.errors(a, b)["rmse"])
    assert {k: v[0] for k, v in found.items()} == {
        "diffuse-kd": "same BRDF: differences are noise",
        "attenuation": "same BRDF: differences are noise",
        "phong-n": "differs by design",
    }
    assert found["diffuse-kd"][1] <= bound and found["attenuation"][1] <= bound, found
    assert found["phong-n"][1] > 2.0 * bound, found


def test_a_principled_row_under_the_occluded_ambient_differs_by_design_and_only_there():
    # Principled sends diffuse and glossy rays in Cycles (two closures) and one BSDF's in Mitsuba: the ambient,
    # unseen by diffuse rays, then differs (docs/mitsuba.md); with the ambient off, or between two Cycles
    # renders, the expectation is one.
    paths = (plans.Column("cycles"), plans.Column("mitsuba"))
    desc = presets.get("principled").scene(SIZE)
    same, why = plans.expectation(desc, paths, (5, 0))
    assert not same and why.startswith("differs by design: the occluded ambient after a principled bounce"), why
    dark = replace(desc, options=replace(desc.options, ambient=False))
    assert plans.expectation(dark, paths, (5, 0)) == (True, "same BRDF: differences are noise")
    assert plans.expectation(presets.get("diffuse-kd").scene(SIZE), paths, (5, 0))[0]  # Lambert: one closure
