"""The interface of issue 16: Add Lobe at Point (the lobe objects, their vertices at the model's values,
visible in the node path's render), Match With Model (the fitted model set, the residual sheet), Compare
Models (the models sheet of the active scene) and Inspect Pixel (the reference's numbers at the pixel)."""

import json

import numpy as np
import pytest

from illumination_lab.addon import build, lobe_mesh, preferences
from illumination_lab.core import fitting, lobes, probe, reference, reflection
from illumination_lab.core.reflection import MODELS
from illumination_lab.core.reflection.directions import Directions
from illumination_lab.nodes.material import read_material
from illumination_lab.operators import inspect_pixel, view
from illumination_lab.sheets import plans

SIZE = (128, 64)


def lobes_colour(model):
    """The model's plot colour (sRGB), linear: what its lobe's emission holds."""
    return [c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4 for c in lobes.colour_of(model)]


@pytest.fixture
def out(tmp_path, monkeypatch):
    monkeypatch.setattr(preferences, "output_folder", lambda context=None: tmp_path)
    monkeypatch.setitem(preferences.DEFAULTS, "samples", 1)
    return tmp_path


def lab(bpy, preset, active=None):
    bpy.ops.illumination_lab.build_slide_scene(preset=preset, width=SIZE[0], height=SIZE[1])
    scene = bpy.data.scenes[build.LAB_SCENE]
    scene.view_layers[0].objects.active = scene.objects[active] if active else None
    scene.view_layers[0].update()  # world matrices (bpy 4.2 evaluates them only on an update)
    return scene


def test_add_lobe_at_the_cursor_makes_one_object_per_model_at_its_values(bpy, out):
    scene = lab(bpy, "blinn-vs-phong", active="Left")
    centre = np.array(scene.objects["Left"].matrix_world.translation)
    scene.cursor.location = tuple(centre + np.array([0.5, -1.5, 0.6]))  # in front, above, to the right
    models = "phong,blinn-phong,ggx"
    assert bpy.ops.illumination_lab.add_lobe(models=models, size=0.8) == {"FINISHED"}
    made = [o for o in scene.objects if o.name.startswith("IL Lobe")]
    assert sorted(o.name for o in made) == ["IL Lobe blinn-phong", "IL Lobe ggx", "IL Lobe phong"]
    # the point and directions, worked here: the sphere's point nearest the cursor, its light and the camera
    N = np.array(scene.cursor.location) - centre
    N /= np.linalg.norm(N)
    P = centre + N
    L = np.array(scene.objects["Light"].matrix_world.translation) - P
    L /= np.linalg.norm(L)
    V = np.array(scene.camera.matrix_world.translation) - P
    V /= np.linalg.norm(V)
    m = read_material(scene.objects["Left"].active_material)
    longest = 0.0
    for obj in made:
        record = json.loads(obj["il_lobe"])
        model = record["model"]
        np.testing.assert_allclose(record["P"], P, atol=1e-5)
        assert obj.active_material.name == f"IL Lobe {model}"  # its own emission material
        tint = next(n for n in obj.active_material.node_tree.nodes if n.bl_idname == "ShaderNodeVectorMath")
        assert tuple(tint.inputs[0].default_value) == pytest.approx(lobes_colour(model), rel=1e-6)  # its own colour
        # the tangent frame, worked here: T along L's projection on the tangent plane, B = N x T; the mesh's
        # local coordinates are in it (float32 relative to P, so read locally, not after the placement)
        T = L - (L @ N) * N
        T /= np.linalg.norm(T)
        frame = np.array([T, np.cross(N, T), N])
        placed = np.array(obj.matrix_world)
        np.testing.assert_allclose(placed[:3, :3], frame.T, atol=1e-6)
        np.testing.assert_allclose(placed[:3, 3], P, atol=1e-5)
        offset = np.array([v.co for v in obj.data.vertices], float) @ frame
        radius = np.linalg.norm(offset, axis=-1)
        keep = radius > 1e-4
        dirs = offset[keep] / radius[keep, None]
        keep_up = dirs @ N > 1e-3  # the open hemisphere (the rim steps with N.V, docs/conventions.md)
        params = dict(record["params"])
        assert params == lobes.matched_params(m, model)  # the material's own width, or the closed form's
        d = Directions(np.broadcast_to(N, dirs.shape), np.broadcast_to(L, dirs.shape), dirs)
        want = record["weight"] * MODELS[model].numpy(d, np.ones(1), params)[..., 0]
        np.testing.assert_allclose((radius[keep] / record["scale"])[keep_up], want[keep_up], rtol=2e-5, atol=1e-6)
        longest = max(longest, radius.max())
    assert longest == pytest.approx(0.8, rel=0.02)  # the largest lobe is `size` long (on the plot's grid)


def test_the_lobe_shows_in_the_node_paths_render(bpy, out):
    scene = lab(bpy, "phong-n", active="Centre")
    before = view.render_view(bpy.context, "nodes")
    x, y = 60, 20
    assert bpy.ops.illumination_lab.add_lobe(source="PIXEL", x=x, y=y, size=1.2) == {"FINISHED"}
    after = view.render_view(bpy.context, "nodes")
    changed = np.abs(after.rgba - before.rgba).max(axis=-1) > 1e-6
    assert changed.sum() > 20  # the lobe objects, drawn in their emission colours
    # each changed pixel is a lobe's colour times its shade (1 facing the camera, 1 - SHADE at the silhouette)
    hues = {m: np.array(lobes_colour(m)) for m in ("lambert", "phong")}
    shown = set()
    for rgb in after.rgba[changed, :3].astype(float):
        for model, hue in hues.items():
            shade = rgb @ hue / (hue @ hue)
            if np.abs(rgb - shade * hue).max() < 1e-5 and 1.0 - lobe_mesh.SHADE - 1e-6 <= shade <= 1.0 + 1e-6:
                shown.add(model)
    assert shown == set(hues)  # both lobes, each in its own colour
    found = probe.probe(view.description(scene), x, y)
    record = json.loads(next(o for o in scene.objects if o.name.startswith("IL Lobe"))["il_lobe"])
    np.testing.assert_allclose(record["P"], found.P, atol=1e-9)  # the pixel's point, as the reference finds it


def test_add_lobe_needs_a_slide_object_or_a_covered_pixel(bpy, out):
    lab(bpy, "phong-n")
    with pytest.raises(RuntimeError, match="make a slide object active"):
        bpy.ops.illumination_lab.add_lobe()
    with pytest.raises(RuntimeError, match="shows no slide object"):
        bpy.ops.illumination_lab.add_lobe(source="PIXEL", x=0, y=0)
    with pytest.raises(RuntimeError, match="unknown reflection models"):
        bpy.ops.illumination_lab.add_lobe(source="PIXEL", x=64, y=32, models="glossy")
    assert not [o for o in bpy.data.objects if o.name.startswith("IL Lobe")]


def test_match_with_model_sets_the_fitted_width_and_opens_the_residual_sheet(bpy, out):
    scene = lab(bpy, "phong-n", active="Left")  # Phong n = 20, k_s = 0.8
    before = read_material(scene.objects["Left"].active_material)
    assert bpy.ops.illumination_lab.match_model(model="ggx") == {"FINISHED"}
    after = read_material(scene.objects["Left"].active_material)
    fit = fitting.fit(lobes.Lobe("phong", {"n": 20.0}, before.ks), "ggx")
    assert after.specular == "ggx" and after.params["roughness"] == pytest.approx(fit.width, rel=1e-6)
    assert after.ks == pytest.approx(min(1.0, fit.scale), rel=1e-6)
    assert read_material(scene.objects["Centre"].active_material).specular == "phong"  # only the active one
    record = json.loads(next((out / "sheets").glob("*-match-*-ggx.json")).read_text())
    assert record["fit"]["residual"] < record["closed"]["residual"]
    ref_before = reference.render(view.description(scene))  # the sheet's heat map: before vs after
    assert record["comparisons"][0]["max_abs"] > 0.01 and ref_before[..., 3].any()
    assert bpy.data.images.get(next((out / "sheets").glob("*-match-*-ggx.png")).name) is not None


def test_match_with_model_refuses_what_has_no_lobe(bpy, out):
    lab(bpy, "diffuse-kd", active="Left")  # k_s = 0
    with pytest.raises(RuntimeError, match="no specular lobe"):
        bpy.ops.illumination_lab.match_model(model="ggx")
    with pytest.raises(RuntimeError, match="no width to fit"):
        bpy.ops.illumination_lab.match_model(model="lambert")


def test_compare_models_builds_the_models_sheet_of_the_active_scene(bpy, out):
    scene = lab(bpy, "rgb")
    scene.objects["Left"].location.z += 0.3  # an edit the sheet must see: it reads the scene, not the preset
    assert bpy.ops.illumination_lab.compare_models() == {"FINISHED"}
    stem = bpy.path.clean_name(scene.name)
    record = json.loads((out / "sheets" / f"models-{stem}.json").read_text())
    assert record["headers"] == [MODELS[m].width.header for m in reflection.ladder()]
    assert [(c["a"], c["b"]) for c in record["comparisons"]] == list(
        zip(record["headers"], record["headers"][1:], strict=False)
    )
    left = next(o for o in record["scene"]["objects"] if o["name"] == "Left")
    assert left["center"][2] == pytest.approx(0.3, abs=1e-6)
    desc = view.description(scene)
    ggx = plans.translated(desc, "ggx")
    want = reflection.closed_form("phong", desc.materials["left"].params["n"], "ggx")
    assert ggx.materials["left"].params["roughness"] == pytest.approx(want)
    assert (out / "sheets" / f"models-{stem}.png").stat().st_size > 10_000


def test_inspect_pixel_prints_the_references_numbers_and_every_render(bpy, out):
    scene = lab(bpy, "rgb", active="Centre")
    bpy.ops.illumination_lab.render_view(renderer="nodes")
    bpy.ops.illumination_lab.render_view(renderer="reference")
    x, y = 64, 30
    assert bpy.ops.illumination_lab.inspect_pixel(x=x, y=y) == {"FINISHED"}
    text = bpy.data.texts[inspect_pixel.TEXT].as_string()
    desc = view.description(scene)
    want = reference.render(desc)[y, x, :3]
    printed = text.split("the reference's pixel (")[1].split(")")[0]
    np.testing.assert_allclose([float(v) for v in printed.split(",")], want, atol=1e-6)
    assert "  nodes: (" in text and "  reference: (" in text
    assert (out / "probes" / f"{bpy.path.clean_name(scene.name)}-probe-{x}-{y}.png").is_file()


def test_a_pixel_under_the_mouse_counts_from_the_top_left():
    assert inspect_pixel.pixel_at(0.0, 0.999, 128, 64) == (0, 0)  # the image's top left
    assert inspect_pixel.pixel_at(0.999, 0.0, 128, 64) == (127, 63)
    assert inspect_pixel.pixel_at(0.5, 0.5, 128, 64) == (64, 31)
    assert inspect_pixel.pixel_at(1.0, 0.5, 128, 64) is None and inspect_pixel.pixel_at(0.5, -0.01, 128, 64) is None


def test_the_image_editors_panel_and_the_match_menu(bpy, out):
    from illumination_lab.ui import panels
    from support.layout import context, draw

    scene = lab(bpy, "rgb", active="Centre")
    ctx = context(scene, scene.objects["Centre"])
    layout = draw(panels.IMAGE_PT_illumination_lab, ctx)
    assert layout.operators() == [("illumination_lab.inspect_pixel", {})] and layout.labels() == []
    bpy.ops.illumination_lab.inspect_pixel(x=64, y=30)
    labels = draw(panels.IMAGE_PT_illumination_lab, ctx).labels()
    assert labels[0] == "pixel (64, 30), geometry from the reference:" and any("N.L" in t for t in labels)
    menu = draw(panels.ILLUMINATION_LAB_MT_match, ctx)
    matches = [("illumination_lab.match_model", {"model": m}) for m in reflection.widths()]
    assert menu.operators() == [*matches, ("illumination_lab.convert_material", {})]
    assert panels.draw_image_menu in bpy.types.IMAGE_MT_image._dyn_ui_initialize()


def test_without_matplotlib_the_sheets_and_the_inspector_go_without_their_plots(bpy, out, monkeypatch):
    """An installed extension has no matplotlib (it bundles OpenImageIO and FLIP only): the lobe rows and the
    inspector's lobe plot are left out and say why; the rest is built."""
    monkeypatch.setattr(lobes, "can_plot", lambda: "matplotlib is not installed in this Python")
    scene = lab(bpy, "phong-n", active="Left")
    assert bpy.ops.illumination_lab.compare_models() == {"FINISHED"}
    record = json.loads((out / "sheets" / f"models-{bpy.path.clean_name(scene.name)}.json").read_text())
    assert record["notes"][-1] == "No lobe row: matplotlib is not installed in this Python."
    assert len(record["comparisons"]) == 4
    assert bpy.ops.illumination_lab.inspect_pixel(x=30, y=30) == {"FINISHED"}
    assert not (out / "probes").exists() and "the reference's pixel" in bpy.data.texts[inspect_pixel.TEXT].as_string()
    assert bpy.ops.illumination_lab.match_model(model="blinn-phong") == {"FINISHED"}
    match = json.loads(next((out / "sheets").glob("*-match-*-blinn-phong.json")).read_text())
    assert match["notes"][-1] == "No lobe row: matplotlib is not installed in this Python."
