"""The panels and menus, drawn into a recording layout in every context they meet; registration cycles;
edits made through the panels' own properties, checked on renders; a saved and reloaded file."""

import sys
from types import SimpleNamespace

import numpy as np
import pytest

from illumination_lab.addon import build, preferences
from illumination_lab.core import parameters, presets, reference
from illumination_lab.nodes.material import read_material
from illumination_lab.operators.view import render_view
from illumination_lab.renderers.registry import RENDERERS
from illumination_lab.ui import panels, registration
from support.layout import context, draw

# The slides' coefficients, the default models' parameters (Lambert has none, Phong its n), then ray tracing's.
MATERIAL_LABELS = [
    *(p.label for p in parameters.COEFFICIENTS.values()),
    "Shininess n",
    *(p.label for p in parameters.RAY.values()),
]
SCENE_PROPS = [
    ("SceneSettings", "ambient"),
    *(("SceneSettings", f"use_{t}") for t in parameters.TERMS),
    ("SceneSettings", "saturation"),
]
FOG_PROPS = [("SceneSettings", k) for k in ("z_a", "z_b", "s_a", "s_b", "fog_color")]
SIZE = (96, 48)


@pytest.fixture
def one_sample(monkeypatch):
    """Renders at one sample per pixel, the pixel centre, whatever the preferences' default."""
    monkeypatch.setitem(preferences.DEFAULTS, "samples", 1)


def lab(bpy, preset="phong-n", size=SIZE):
    bpy.ops.illumination_lab.build_slide_scene(preset=preset, width=size[0], height=size[1])
    return bpy.data.scenes[build.LAB_SCENE]


def contexts(bpy):
    """The three contexts a panel meets: no scene built, a slide object active, a non-slide object active."""
    empty = context(bpy.context.scene)
    scene = lab(bpy)
    slide = context(scene, scene.objects["Left"])
    cube = bpy.data.objects.new("Cube", bpy.data.meshes.new("Cube"))
    cube.data.materials.append(bpy.data.materials.new("Plain"))
    scene.collection.objects.link(cube)
    return {"empty": empty, "slide": slide, "other": context(scene, cube)}


def registered_modules() -> list:
    """Every module the add-on registers, the data side's (addon/session.py) included."""
    return [m for module in registration.MODULES for m in getattr(module, "MODULES", (module,))]


def registered_state(bpy) -> dict:
    lists = {name: getattr(bpy.app.handlers, name) for name in dir(bpy.app.handlers) if name[0] != "_"}
    handlers = {name: len(funcs) for name, funcs in lists.items() if isinstance(funcs, list)}
    classes = [cls for module in registered_modules() for cls in getattr(module, "CLASSES", ())]
    return {
        "classes": sum(cls.is_registered for cls in classes),
        "types": sum(
            hasattr(bpy.types, cls.__name__)
            for cls in classes
            if issubclass(cls, bpy.types.Operator | bpy.types.Panel | bpy.types.Menu)
        ),
        "pointers": sum(hasattr(t, "illumination_lab") for t in (bpy.types.Scene, bpy.types.Light, bpy.types.Object)),
        "handlers": handlers,
        "render menu": sum(f is panels.draw_render_menu for f in bpy.types.TOPBAR_MT_render._dyn_ui_initialize()),
        "image menu": sum(f is panels.draw_image_menu for f in bpy.types.IMAGE_MT_image._dyn_ui_initialize()),
        "drivers": sum(
            len(block.animation_data.drivers)
            for coll in (bpy.data.node_groups, bpy.data.objects, bpy.data.materials)
            for block in coll
            if block.animation_data
        ),
    }


def test_register_and_unregister_20_times_leave_nothing_behind(bpy, one_sample):
    scene = lab(bpy)
    package = sys.modules["illumination_lab"]
    on = registered_state(bpy)
    n_classes = sum(len(getattr(m, "CLASSES", ())) for m in registered_modules())
    # 3 property groups, the preferences, 11 operators, 5 menus (presets, main, a model menu per term, match
    # with model), 6 panels in each of 2 editors and the Image Editor's pixel panel
    assert on["classes"] == n_classes == 33 and on["types"] == 11 + 5 + 13
    assert on["pointers"] == 3 and on["render menu"] == on["image menu"] == 1
    assert on["drivers"] == 10 + 17 + 5  # the point light's 10 sources (S7: 3 position, 3 colour, power, c1-c3),
    # the model's 17 scene values (5 terms, fog on, clamp, Z_A, Z_B, S_A, S_B, I_a and I_B per channel) and
    # the exact spheres' 5 camera values (pixel pitch, half width and height, orthographic, clip start)
    for _ in range(20):
        package.unregister()
        off = registered_state(bpy)
        assert off["classes"] == off["types"] == off["pointers"] == off["render menu"] == off["image menu"] == 0
        assert not any(hasattr(bpy.types, cls.bl_idname) for cls in panels.CLASSES)
        assert off["handlers"] == {
            **on["handlers"],
            "depsgraph_update_post": on["handlers"]["depsgraph_update_post"] - 1,
        }
        assert off["drivers"] == on["drivers"]  # the file's drivers are data: untouched
        package.register()
        assert registered_state(bpy) == on
    scene.objects["Light"].location.x += 1.0  # the bindings still work: the render follows the light
    result = render_view(context(scene), "nodes")
    p = result.passes
    expected = reference.shade_passes(result.scene, p["Position"].astype(float), p["Normal"].astype(float), p["index"])
    covered = result.rgba[..., 3] > 0
    assert covered.sum() > 500 and np.abs(result.rgba[..., :3] - expected[..., :3])[covered].max() < 1e-5


def test_every_panel_is_registered_once_per_editor(bpy):
    assert len(panels.VIEW3D_PANELS) == len(panels.MATERIAL_PANELS) == 1 + len(panels.SECTIONS) == 6
    for cls in (*panels.VIEW3D_PANELS, *panels.MATERIAL_PANELS):
        assert cls.is_registered and getattr(bpy.types, cls.bl_idname) is cls
    assert {c.bl_category for c in panels.VIEW3D_PANELS} == {"Illumination Lab"}
    assert {c.bl_context for c in panels.MATERIAL_PANELS} == {"material"}


def by_key(classes):
    return {cls.bl_idname.rpartition("illumination_lab")[2].lstrip("_") or "root": cls for cls in classes}


def test_root_panel_offers_the_preset_menu(bpy):
    for name, ctx in contexts(bpy).items():
        layout = draw(by_key(panels.VIEW3D_PANELS)["root"], ctx)
        assert [c.data for c in layout.of("menu")] == ["ILLUMINATION_LAB_MT_presets"]
        assert any("Builds into" in t for t in layout.labels()) == (name == "empty")


def test_material_panel_edits_the_group_node_of_the_active_material(bpy):
    ctxs = contexts(bpy)
    layout = draw(by_key(panels.VIEW3D_PANELS)["material"], ctxs["slide"])
    assert layout.props() == [(label, "default_value") for label in MATERIAL_LABELS]
    node = ctxs["slide"].object.active_material.node_tree.nodes["Illumination Model"]
    assert all(c.data.node == node for c in layout.of("prop"))  # the node's own sockets, not copies
    assert layout.operators() == [
        *(("illumination_lab.set_shading", {"shading": s}) for s in ("PER_PIXEL", "GOURAUD", "FLAT")),
        ("illumination_lab.add_lobe", {}),
    ]
    assert [c.options.get("depress") for c in layout.of("operator")] == [True, False, False, None]
    assert "ILLUMINATION_LAB_MT_match" in [c.data for c in layout.of("menu")]
    for name in ("empty", "other"):
        layout = draw(by_key(panels.VIEW3D_PANELS)["material"], ctxs[name])
        assert layout.props() == [] and layout.labels() == ["The active object has no slide material"]


def test_model_panel_shows_ambient_terms_and_saturation_in_every_context(bpy):
    for ctx in contexts(bpy).values():
        layout = draw(by_key(panels.VIEW3D_PANELS)["model"], ctx)
        assert layout.props() == SCENE_PROPS and layout.of("prop")[0].data == ctx.scene.illumination_lab


@pytest.mark.parametrize(
    ("preset", "expected"),
    [
        (
            "phong-n",
            [("PointLight", "type"), ("PointLight", "color"), ("PointLight", "energy")]
            + [("LightSettings", c) for c in ("c1", "c2", "c3")],
        ),
        (
            "spot-only",
            [("SpotLight", "type"), ("SpotLight", "color"), ("SpotLight", "energy")]
            + [("LightSettings", c) for c in ("c1", "c2", "c3")]
            + [("SpotLight", "spot_size"), ("LightSettings", "spot_exponent")],
        ),
    ],
)
def test_lights_panel_shows_each_light_with_its_model_settings(bpy, preset, expected):
    scene = lab(bpy, preset)
    layout = draw(by_key(panels.VIEW3D_PANELS)["lights"], context(scene))
    assert layout.props() == expected
    sun = bpy.data.objects.new("Sun", bpy.data.lights.new("Sun", "SUN"))
    area = bpy.data.objects.new("Area", bpy.data.lights.new("Area", "AREA"))
    scene.collection.objects.link(sun)
    scene.collection.objects.link(area)
    layout = draw(by_key(panels.VIEW3D_PANELS)["lights"], context(scene))
    sun_props = [("SunLight", "type"), ("SunLight", "color"), ("SunLight", "energy")]  # at infinity: no f_at
    assert layout.props() == [("AreaLight", "type"), *expected, *sun_props]  # by name: Area, Light/Spot, Sun
    assert [t for t in layout.labels() if "point, spot and sun" in t] == [
        "The model has point, spot and sun lights only: this one adds nothing"
    ]


def test_lights_panel_says_when_there_are_none(bpy):
    layout = draw(by_key(panels.VIEW3D_PANELS)["lights"], context(bpy.context.scene))
    assert layout.props() == [] and layout.labels() == ["The scene has no lights"]


def test_fog_panel_toggles_fog_in_its_header_and_picks_z_from_the_camera(bpy):
    for ctx in contexts(bpy).values():
        cls = by_key(panels.VIEW3D_PANELS)["fog"]
        assert draw(cls, ctx, "draw_header").props() == [("SceneSettings", "use_fog")]
        layout = draw(cls, ctx)
        assert layout.props() == FOG_PROPS and layout.operators() == [("illumination_lab.fog_from_view", {})]
        assert {c.state["active"] for c in layout.of("prop")} == {ctx.scene.illumination_lab.use_fog}


def test_render_panel_has_a_button_per_registered_renderer_and_the_sheet(bpy, monkeypatch):
    monkeypatch.setitem(RENDERERS, "late", SimpleNamespace(summary="a renderer registered after the add-on"))
    for ctx in contexts(bpy).values():
        layout = draw(by_key(panels.VIEW3D_PANELS)["render"], ctx)
        expected = [("illumination_lab.render_view", {"renderer": n}) for n in RENDERERS]
        assert layout.operators() == [
            *expected,
            ("illumination_lab.build_sheet", {}),
            ("illumination_lab.compare_models", {}),
        ]
        assert "late" in [p["renderer"] for _, p in layout.operators()[:-2]]
        assert layout.labels() == [str(preferences.output_folder(ctx))]


def test_material_properties_show_the_same_panels_for_slide_materials_only(bpy):
    ctxs = contexts(bpy)
    for name, ctx in ctxs.items():
        tab = context(ctx.scene, ctx.object, material_tab=True)
        for key, cls in by_key(panels.MATERIAL_PANELS).items():
            assert cls.poll(tab) == (name == "slide")
            if name == "slide":
                view3d = by_key(panels.VIEW3D_PANELS)[key]
                assert draw(cls, tab).calls == draw(view3d, ctx).calls


def test_preset_menu_builds_each_preset_with_its_slide_as_tooltip(bpy):
    from illumination_lab.operators.build_scene import ILLUMINATION_LAB_OT_build_slide_scene as Build

    layout = draw(panels.ILLUMINATION_LAB_MT_presets, context(bpy.context.scene))
    assert layout.operators() == [("illumination_lab.build_slide_scene", {"preset": n}) for n in presets.PRESETS]
    assert [c.options["text"] for c in layout.of("operator")] == [
        f"{p.slide} {p.title}" for p in presets.PRESETS.values()
    ]
    for p in presets.PRESETS.values():
        assert Build.description(None, SimpleNamespace(preset=p.name)) == p.summary


def test_every_operator_is_in_the_render_menu_so_f3_finds_it(bpy):
    assert panels.draw_render_menu in bpy.types.TOPBAR_MT_render._dyn_ui_initialize()
    ctx = context(bpy.context.scene)
    top = draw(SimpleNamespace(draw=panels.draw_render_menu), ctx)
    assert [c.data for c in top.of("menu")] == ["ILLUMINATION_LAB_MT_main"]
    main = draw(panels.ILLUMINATION_LAB_MT_main, ctx)
    reached = {c.data for c in main.of("operator") + main.of("operator_menu_enum")}
    for menu in main.of("menu"):
        reached |= {c.data for c in draw(getattr(bpy.types, menu.data), ctx).of("operator")}
    operators = {
        cls.bl_idname
        for m in registration.MODULES
        for cls in getattr(m, "CLASSES", ())
        if issubclass(cls, bpy.types.Operator)
    }
    assert reached == operators and len(operators) == 11
    for idname in operators:
        prefix, name = idname.split(".")
        cls = getattr(bpy.types, f"{prefix.upper()}_OT_{name}")
        assert cls.__doc__ and cls.bl_options == {"REGISTER", "UNDO"}


# -- edits through the panels' properties, seen on renders ---------------------------------------------


def panel_prop(cls, ctx, owner, name):
    """The (data, property) a panel draws for `owner`/`name`: what a click in that field edits."""
    calls = [
        c
        for c in draw(cls, ctx).of("prop")
        if (getattr(c.data, "name", None) == owner or c.data.bl_rna.identifier == owner) and c.name == name
    ]
    assert len(calls) == 1
    return calls[0].data, calls[0].name


def pixels(result, name):
    return result.rgba[result.passes["index"] == [o.name for o in result.scene.objects].index(name)]


def test_ambient_coefficient_edited_in_the_panel_is_what_t1_renders(bpy, one_sample):
    """T1: I = I_a k_a with I_a = 1, so every covered pixel of a sphere reads its k_a."""
    scene = lab(bpy, "ambient")
    ctx = context(scene, scene.objects["Left"])
    data, name = panel_prop(by_key(panels.VIEW3D_PANELS)["material"], ctx, "Ambient k_a", "default_value")
    before = render_view(ctx, "nodes")
    setattr(data, name, 0.25)
    after = render_view(ctx, "nodes")
    for sphere, ka_before, ka_after in (("Left", 0.4, 0.25), ("Centre", 0.8, 0.8), ("Right", 0.6, 0.6)):
        assert pixels(before, sphere).shape[0] > 300
        np.testing.assert_allclose(pixels(before, sphere)[:, :3], ka_before, atol=1e-6, rtol=0)
        np.testing.assert_allclose(pixels(after, sphere)[:, :3], ka_after, atol=1e-6, rtol=0)


def test_light_intensity_edited_in_the_panel_scales_the_diffuse_term(bpy, one_sample):
    """T3 with I_L from 0.8 to 0.4: I - I_a k_a = I_L k_d (N.L) halves on every pixel; the ambient stays."""
    scene = lab(bpy, "diffuse-kd")
    ctx = context(scene)
    data, name = panel_prop(by_key(panels.VIEW3D_PANELS)["lights"], ctx, "PointLight", "energy")
    before = render_view(ctx, "nodes")
    setattr(data, name, 0.4)
    after = render_view(ctx, "nodes")
    ambient = 0.5 * 0.4
    covered = before.rgba[..., 3] > 0
    assert (covered & (before.rgba[..., 0] > ambient + 0.1)).sum() > 500  # well lit pixels
    np.testing.assert_allclose(after.rgba[covered, :3] - ambient, 0.5 * (before.rgba[covered, :3] - ambient), atol=2e-6)


def test_term_switched_off_in_the_panel_renders_as_the_reference_without_it(bpy, one_sample):
    scene = lab(bpy, "phong-n")
    ctx = context(scene)
    data, name = panel_prop(by_key(panels.VIEW3D_PANELS)["model"], ctx, "SceneSettings", "use_specular")
    before = render_view(ctx, "nodes")
    setattr(data, name, False)
    after = render_view(ctx, "nodes")
    assert not after.scene.options.specular
    p = after.passes
    expected = reference.shade_passes(after.scene, p["Position"].astype(float), p["Normal"].astype(float), p["index"])
    covered = after.rgba[..., 3] > 0
    assert np.abs(after.rgba[..., :3] - expected[..., :3])[covered].max() < 1e-5
    assert (before.rgba[..., :3] - after.rgba[..., :3])[covered].max() > 0.3  # the highlights are gone


@pytest.mark.parametrize(("preset", "drivers"), [("multi-light", 47), ("shading", 142)])
def test_saved_and_reloaded_file_keeps_materials_groups_drivers_and_light_bindings(
    bpy, tmp_path, one_sample, preset, drivers
):
    scene = lab(bpy, preset)
    setattr(
        *panel_prop(
            by_key(panels.VIEW3D_PANELS)["material"],
            context(scene, scene.objects["Centre"]),
            "Diffuse k_d",
            "default_value",
        ),
        0.7,
    )
    before = render_view(context(scene), "nodes")
    state = registered_state(bpy)
    groups = sorted(g.name for g in bpy.data.node_groups)
    materials = {m.name: read_material(m) for m in bpy.data.materials}
    path = tmp_path / "lab.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(path))
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.wm.open_mainfile(filepath=str(path))
    scene = bpy.data.scenes[build.LAB_SCENE]
    assert sorted(g.name for g in bpy.data.node_groups) == groups
    assert {m.name: read_material(m) for m in bpy.data.materials} == materials
    # point + spot: 10 + 15 light sources, 17 scene values and 5 camera values of the exact spheres' group;
    # shading: 3 model groups and mesh shading
    # (17 each), shader and geometry light rigs (10 each), 18 material inputs per mesh modifier
    assert registered_state(bpy)["drivers"] == state["drivers"] == drivers
    assert all(fc.driver.is_valid for g in bpy.data.node_groups if g.animation_data for fc in g.animation_data.drivers)
    again = render_view(context(scene), "nodes")
    assert np.array_equal(again.rgba, before.rgba)
    light = next(o for o in scene.objects if o.type == "LIGHT")
    light.location.z -= 1.5  # the reloaded drivers still follow the light
    moved = render_view(context(scene), "nodes")
    p = moved.passes
    expected = reference.shade_passes(moved.scene, p["Position"].astype(float), p["Normal"].astype(float), p["index"])
    covered = moved.rgba[..., 3] > 0
    assert np.abs(moved.rgba[..., :3] - expected[..., :3])[covered].max() < 1e-5
    assert np.abs(moved.rgba[..., :3] - before.rgba[..., :3])[covered].max() > 0.05
