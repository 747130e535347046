"""Reflection models are units: a model defined here, registered with one call, is chosen by a material
and rendered by every path that reads the registry (the gate, numpy, the live groups, the constant
graphs, Cycles' counterpart), with its own parameters as sockets, and compared by every feature that reads
its declared width (Match With Model, the fit, the closed-form maps, the ladder, the models sheet, the
lobes, the energy audit), without touching another file."""

import ast
import dataclasses
from pathlib import Path

import numpy as np
import pytest

from illumination_lab.core import energy, fitting, lobes, parameters, presets, reference, reflection
from illumination_lab.core.camera import view_vectors
from illumination_lab.core.reflection import translate
from illumination_lab.core.reflection.base import Counterpart, ReflectionModel, SphereRow, Width
from illumination_lab.core.scene import Material, Scene, SceneError
from illumination_lab.renderers.registry import RENDERERS
from support.render import assert_within_bound, render_live

# The test's own model, w (R.V)^m on the lit side, Phong's lobe scaled: two parameters of its own, and the
# width of (R.V)^m declared as Phong's is (the closed-form maps' own functions), a header and the last rung.
WEIGHT = parameters.Param("test_weight", "Test Weight w", 0.5, 0.0, 1.0, "Height of the test lobe", "FACTOR")
SHARPNESS = parameters.Param("test_exponent", "Test Exponent m", 1.0, 0.0, 1.0e4, "Sharpness of the test lobe")


def numpy(d, colour, params):
    return colour * np.power(d.RV, params["test_exponent"]) * params["test_weight"] * d.lit


def nodes(g, d, colour, params):
    lobe = g.mul(g.math("POWER", d.RV, params["test_exponent"]), params["test_weight"])
    return g.scale(colour, g.mul(lobe, d.lit))


THROWAWAY = ReflectionModel(
    name="test-lobe",
    term="specular",
    title="w (R·V)^m",
    source="this test",
    params=(WEIGHT, SHARPNESS),
    numpy=numpy,
    nodes=nodes,
    counterpart=Counterpart("ShaderNodeBsdfGlossy", ("glossy",), lambda p: {"Roughness": 0.5}),
    width=Width("test_exponent", translate.blinn_exponent, translate.phong_exponent, (0.05, 1.0e4), "Test", 99),
)


GLOSSY = {"ShaderNodeBsdfGlossy", "ShaderNodeBsdfAnisotropic"}  # Blender 4.0 on names the Glossy BSDF the latter


@pytest.fixture
def registered():
    reflection.register(THROWAWAY)
    yield THROWAWAY
    reflection.unregister(THROWAWAY.name)


def scene_with_the_lobe(weight: float) -> Scene:
    desc = presets.get("phong-ks").scene((96, 48))
    desc.options.saturation = "none"
    for m in desc.materials.values():
        m.specular, m.params = "test-lobe", {"test_weight": weight}
    return Scene.from_dict(desc.to_dict())  # through the gate, as every entry point


def test_the_gate_takes_the_new_model_and_its_parameter_and_refuses_what_it_does_not_own(registered):
    desc = scene_with_the_lobe(0.25)
    assert desc.materials["left"].specular == "test-lobe" and desc.materials["left"].test_weight == 0.25
    d = desc.to_dict()
    d["materials"]["left"]["test_weight"] = 2.0
    with pytest.raises(SceneError, match=r"materials\['left'\].test_weight = 2.0 is out of range; allowed \[0, 1\]"):
        Scene.from_dict(d)
    d["materials"]["left"] = {**d["materials"]["left"], "test_weight": 0.5, "n": 5.0}  # Phong's, not the lobe's
    with pytest.raises(SceneError, match=r"unknown key\(s\) \['n'\]"):
        Scene.from_dict(d)


def test_the_numpy_sum_uses_the_chosen_model(registered):
    """At the centre sphere's brightest highlight pixel the specular term is w R.V: half of it at w = 0.5,
    against the same scene at w = 1, by the reference's own geometry (an independent ray cast)."""
    half, full = (reference.render(scene_with_the_lobe(w)) for w in (0.5, 1.0))
    no_spec = presets.get("phong-ks").scene((96, 48))
    no_spec.options.specular, no_spec.options.saturation = False, "none"
    base = reference.render(no_spec)
    covered = base[..., 3] > 0
    # the reference's float32 output rounds each value (up to 2) by at most 1.2e-7
    np.testing.assert_allclose((half - base)[covered, :3] * 2.0, (full - base)[covered, :3], atol=1e-6)
    assert (full - base)[covered, :3].max() > 0.3  # k_s up to 0.8 times R.V near 1


def test_a_model_defined_in_a_test_renders_alike_in_nodes_and_numpy(bpy, registered):
    desc = scene_with_the_lobe(0.7)
    for result in (RENDERERS["nodes"].run(desc), render_live(desc)):
        assert_within_bound(result)  # the index pass numbers the objects as result.scene lists them
    group = bpy.data.node_groups["IL Point Light [lambert + test-lobe]"]
    assert "Test Weight w" in {s.name for s in group.interface.items_tree if s.in_out == "INPUT"}
    assert "Shininess n" not in {s.name for s in group.interface.items_tree}


def test_the_new_models_counterpart_is_what_cycles_renders(bpy, registered):
    result = RENDERERS["cycles-matched"].run(scene_with_the_lobe(0.7), spp=1)
    mats = [o.active_material for o in bpy.data.scenes["IL Render"].objects if o.type == "MESH"]
    glossy = [n for m in mats for n in m.node_tree.nodes if n.bl_idname in GLOSSY]
    assert len(glossy) == 3 and all(n.inputs["Roughness"].default_value == 0.5 for n in glossy)
    assert result.rgba[..., 3].max() == 1.0


def test_a_material_cannot_name_an_unknown_model():
    d = presets.get("rgb").scene((8, 4)).to_dict()
    d["materials"]["left"]["specular"] = "nonsense"
    with pytest.raises(SceneError, match=r"materials\['left'\].specular = 'nonsense' is not one of \['phong'"):
        Scene.from_dict(d)


def test_two_models_may_not_give_one_key_two_meanings():
    clash = ReflectionModel(
        "clash", "specular", "", "", (parameters.Param("n", "n", 1.0, 0.0, 2.0, "another n"),), numpy, nodes, None
    )
    with pytest.raises(ValueError, match="parameter 'n' differs from 'phong'"):
        reflection.register(clash)
    assert "clash" not in reflection.MODELS


def test_materials_default_to_the_slides_models():
    m = Material(ka=0.3)
    assert (m.diffuse, m.specular, m.params) == ("lambert", "phong", {"n": 20.0})


def test_with_models_keeps_the_shared_parameters_and_defaults_the_rest(registered):
    m = Material(ka=0.3, ks=0.7, n=12.0)
    lobe = m.with_models(specular="test-lobe")
    assert (lobe.ka, lobe.ks, lobe.params) == (0.3, 0.7, {"test_weight": 0.5, "test_exponent": 1.0})
    assert lobe.with_models(specular="phong").params == {"n": 20.0}  # n was not the lobe's: its default


def test_the_cli_sets_a_model_and_a_parameter_per_material(tmp_path, registered):
    """--set reaches the description the renderer reads; the gate answers for a parameter the model lacks."""
    import json
    import subprocess
    import sys
    from pathlib import Path

    script = Path(__file__).resolve().parents[2] / "samples" / "render.py"
    out = tmp_path / "x.exr"
    base = [sys.executable, str(script), "--preset", "rgb", "--renderer", "reference", "--size", "32", "16"]
    ok = subprocess.run([*base, "--set", "left.n=3", "--set", "*.ks=0.25", "--out", str(out)], capture_output=True)
    assert ok.returncode == 0, ok.stderr
    mats = json.loads(out.with_suffix(".json").read_text())["materials"]
    assert [(m["n"], m["ks"]) for m in mats.values()] == [(3.0, 0.25), (5.0, 0.25), (40.0, 0.25)]
    bad = subprocess.run([*base, "--set", "left.roughness=0.3", "--out", str(tmp_path / "y.exr")], capture_output=True)
    assert bad.returncode == 2 and b"unknown key(s) ['roughness']" in bad.stderr and len(bad.stderr.splitlines()) == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["x.exr", "x.json"]


def test_a_sweep_over_the_specular_model(registered):
    from illumination_lab.sheets import plans

    key, values = plans.parse_sweep("specular=phong,test-lobe")
    plan = plans.sweep("rgb", key, values, (32, 16), [plans.Column("reference")])
    assert [{m.specular for m in r.scene.materials.values()} for r in plan.rows] == [{"phong"}, {"test-lobe"}]
    assert [r.title for r in plan.rows] == ["specular = phong", "specular = test-lobe"]
    with pytest.raises(ValueError, match=r"\['nonsense'\] are not specular models"):
        plans.parse_sweep("specular=phong,nonsense")


@pytest.mark.parametrize("model", ["test-lobe", "ggx"])
@pytest.mark.parametrize("preset", ["phong-ks", "shading"])
def test_the_panel_switches_a_materials_model_and_the_render_follows(bpy, registered, preset, model):
    """The operator behind the panel's model menu: the new pair's group, the shared values kept, the new
    parameters at their defaults; spheres and polygon meshes (their Mesh Shading rebound) render the new
    model, each object on as many pixels of the object-index pass as before (GGX has a parameter more than
    Phong: the group's sockets are numbered apart from the old one's)."""
    from illumination_lab.addon import build
    from illumination_lab.nodes.material import illumination_node, read_material
    from support.render import render_nodes_in_place

    first = render_live(presets.get(preset).scene((96, 48)))
    scene = build.lab_scene()
    obj = scene.objects["Centre"]
    scene.view_layers[0].objects.active = obj
    before = read_material(obj.active_material)
    with bpy.context.temp_override(scene=scene, object=obj, active_object=obj):
        assert bpy.ops.illumination_lab.set_reflection_model(term="specular", model=model) == {"FINISHED"}
        with pytest.raises(RuntimeError, match=r"'nonsense' is not a specular model; known: phong, .*test-lobe"):
            bpy.ops.illumination_lab.set_reflection_model(term="specular", model="nonsense")
    after = read_material(obj.active_material)
    defaults = {p.key: p.default for p in reflection.MODELS[model].params}
    assert after.specular == model and after.params == pytest.approx(defaults, rel=1e-7)  # float32 sockets
    assert (after.ka, after.ks, after.shading) == (before.ka, before.ks, before.shading)
    assert f"[lambert + {model}]" in illumination_node(obj.active_material).node_tree.name
    result = render_nodes_in_place(bpy)
    assert {m.specular for m in result.scene.materials.values()} == {"phong", model}
    covered = [{o.name: (r.passes["index"] == k).sum() for k, o in enumerate(r.scene.objects)} for r in (first, result)]
    assert covered[1] == covered[0] and min(covered[0].values()) > 100
    assert_within_bound(result)


def test_a_counterpart_says_where_it_is_exact():
    """The Glossy BSDF has no Fresnel: Beckmann's and GGX's counterparts are exact at F0 = 1 only."""
    for name in ("beckmann", "ggx"):
        c = reflection.MODELS[name].counterpart
        assert c.is_exact({"roughness": 0.4, "f0": 1.0}) and not c.is_exact({"roughness": 0.4, "f0": 0.04})
    assert reflection.MODELS["lambert"].counterpart.is_exact({})
    assert not reflection.MODELS["phong"].counterpart.is_exact({"n": 20.0})
    oren_nayar = reflection.MODELS["oren-nayar-cycles"].counterpart  # its multiple scattering is 5.0's
    assert oren_nayar.is_exact({}, (5, 0, 1)) and oren_nayar.is_exact({})
    assert not oren_nayar.is_exact({}, (4, 2, 0)) and not oren_nayar.is_exact({}, (5, 3, 0))


# -- compared as the built-in models are: every feature reads the width the model declares ----------------

PHONG_20 = lobes.Lobe("phong", {"n": 20.0}, 0.8)  # the slides' T4 left sphere: k_s 0.8 (R.V)^20


def test_the_fit_and_the_closed_form_match_phong_with_the_new_model(registered):
    """0.8 (R.V)^20 is k_s w (R.V)^m at w = 1/2 (its default), m = 20, k_s = 1.6: the fit finds that,
    leaving nothing, and the closed form returns m = 20 through n' and back; its table has the new model's row."""
    fit = fitting.fit(PHONG_20, "test-lobe")
    assert fit.params == {"test_weight": 0.5, "test_exponent": pytest.approx(20.0, rel=1e-6)}
    assert fit.scale == pytest.approx(0.8 / 0.5, rel=1e-6) and fit.residual < 1e-6
    assert reflection.closed_form("phong", 20.0, "test-lobe") == pytest.approx(20.0, rel=1e-12)
    rows = fitting.table([PHONG_20])
    assert [r["target"] for r in rows][-1] == "test-lobe" and rows[-1]["parameter"] == "test_exponent"


def test_the_ladder_the_models_sheet_and_the_lobes_take_the_new_model(registered):
    from illumination_lab.sheets import plans

    assert reflection.ladder()[-1] == "test-lobe" and "test-lobe" in reflection.widths()
    row = presets._ladder()  # the ladder preset as it would be built with the model registered
    assert row.names[-1] == "Test" and row.materials[-1]["test_exponent"] == pytest.approx(20.0, rel=1e-12)
    plan = plans.model_sheet("phong-n", (64, 32), [plans.Column("reference")])
    assert plan.headers[-1] == "Test" and plan.pictures[len(reflection.ladder()) - 1].title == "Test"
    desc = presets.get("phong-n").scene((64, 32))
    own = {k: m.params["n"] for k, m in desc.materials.items()}
    translated = plan.cell(0, len(reflection.ladder()) - 1)[0]  # each material at its own n's width
    assert {m.specular for m in translated.materials.values()} == {"test-lobe"}
    assert {k: m.params["test_exponent"] for k, m in translated.materials.items()} == pytest.approx(own, rel=1e-12)
    (lobe,) = lobes.material_lobes(desc.materials["left"], ("test-lobe",))
    assert lobe.weight == 0.8 and lobe.params == pytest.approx({"test_weight": 0.5, "test_exponent": 20.0}, rel=1e-12)


def test_the_energy_audit_reads_the_new_models_albedo(registered):
    """The white furnace of w (R.V)^m at w = 1/2: within 30 degrees of the normal its albedo is Phong's 2 / (m + 1)
    times 1/2 (tests/test_energy.py's closed form), up to the lobe's part below the horizon, at least 60
    degrees from its peak: (1/2)^m over at most 2 pi / pi, 2e-6 at m = 20."""
    material = Material(kd=0.0, ks=1.0, specular="test-lobe", test_exponent=20.0)
    desc = energy.furnace_scene(material)
    rgba, error = energy.furnace(desc)
    g = reference.geometry(desc)
    mu = np.sum(g["N"] * view_vectors(desc.camera, g["P"])[0], axis=-1)
    near = (g["index"] == 0) & (mu > np.cos(np.radians(25.0)))
    assert near.sum() > 100
    np.testing.assert_allclose(rgba[near, :3], 0.5 * 2.0 / 21.0, atol=error + 2e-6 + 1e-7)


def test_match_with_model_offers_and_fits_the_new_model(bpy, registered, tmp_path, monkeypatch):
    """The Match menu lists it; the operator gives the active material (T5's left: k_s 0.4 (R.V)^5) the
    width m = 5 and the k_s of the same lobe, k_s w = 0.4 at w = 1/2: k_s = 0.8."""
    from illumination_lab.addon import build, preferences
    from illumination_lab.nodes.material import read_material
    from illumination_lab.ui import panels
    from support.layout import context, draw

    monkeypatch.setattr(preferences, "output_folder", lambda context=None: tmp_path)
    bpy.ops.illumination_lab.build_slide_scene(preset="phong-ks", width=64, height=32)
    scene = bpy.data.scenes[build.LAB_SCENE]
    scene.view_layers[0].objects.active = scene.objects["Left"]
    scene.view_layers[0].update()
    menu = draw(panels.ILLUMINATION_LAB_MT_match, context(scene, scene.objects["Left"]))
    assert ("illumination_lab.match_model", {"model": "test-lobe"}) in menu.operators()
    assert bpy.ops.illumination_lab.match_model(model="test-lobe") == {"FINISHED"}
    after = read_material(scene.objects["Left"].active_material)
    assert after.specular == "test-lobe" and after.ks == pytest.approx(0.4 / 0.5, rel=1e-5)
    assert after.params["test_exponent"] == pytest.approx(5.0, rel=1e-5)


# -- the registry is the one place that names the models -------------------------------------------------


def test_the_slide_deck_takes_the_models_rows_where_they_name_their_place():
    """The deck (make demo) as the lecture orders it, the model rows joining in after the scene each
    names: the list below is the deck before the rows named their places."""
    assert list(presets.SLIDES) == [
        *("ambient", "diffuse-ka", "diffuse-kd", "phong-n", "phong-ks", "blinn-vs-phong", "oren-nayar", "rgb"),
        *("intrinsic", "attenuation", "fog", "fog-off", "multi-light", "point-only", "spot-only", "saturation"),
        *("saturation-normalize", "shading", "shadows", "whitted", "antialias", "ggx-vs-beckmann"),
    ]
    row = SphereRow("x", "this test", "x", "x", ({"ka": 0.2},), deck_after="nonsense")
    reflection.register(dataclasses.replace(THROWAWAY, presets=(row,)))
    try:
        with pytest.raises(ValueError, match=r"preset 'x': its deck_after 'nonsense' is no scene of the deck"):
            presets.deck(tuple(presets.SLIDES.values()))
    finally:
        reflection.unregister(THROWAWAY.name)


ROOT = Path(__file__).resolve().parents[2]
OWN = ("core/reflection", "tests", "docs")  # the models' own files, and what tests and documents them
# A model's name as a string literal anywhere else, and why it is not a model key.
NOT_MODELS = {
    ("core/scene.py", "phong"): "LEGACY_SHADING: the shading value files held before S15 was named per-pixel",
}


def model_name_literals() -> set[tuple[str, str]]:
    """(file, name) for each string constant equal to a built-in model's name in the project's *.py
    outside OWN and hidden folders (.venv)."""
    names, found = set(reflection.MODELS), set()
    for path in ROOT.rglob("*.py"):
        rel = path.relative_to(ROOT)
        if any(part.startswith(".") for part in rel.parts) or rel.as_posix().startswith(OWN):
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Constant) and node.value in names:
                found.add((rel.as_posix(), node.value))
    return found


def test_no_file_but_the_models_own_names_a_model():
    """Adding a model is its file and its line in core/reflection/__init__.py: nothing else names one
    (the deck, the doc pictures, the ladder read the registry), but for the listed values that are not
    model keys."""
    assert model_name_literals() == set(NOT_MODELS)
