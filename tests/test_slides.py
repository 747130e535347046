"""The slides' facts, measured on node renders: each figure shows what the lecture says it shows."""

import numpy as np
import pytest

from illumination_lab.addon import build
from illumination_lab.core import illumination, polymesh, presets, reference, vectors
from illumination_lab.core.camera import frame
from illumination_lab.core.scene import Scene
from support.render import max_error, render_live

SIZE = (256, 128)


def per_object(result, name):
    k = [o.name for o in result.scene.objects].index(name)
    return result.passes["index"] == k


def brightest(result, name):
    """(row, col) of the brightest pixel of an object."""
    mask = per_object(result, name)
    return np.unravel_index(np.where(mask, result.rgba[..., :3].sum(-1), -1).argmax(), mask.shape)


def test_phong_highlight_shrinks_as_n_grows(bpy):
    """T4: pixels above 0.75 (the highlight) per sphere, n = 5 (centre) > 20 (left) > 40 (right)."""
    result = render_live(presets.get("phong-n").scene(SIZE))
    area = {o.name: int((result.rgba[..., 0] > 0.75)[per_object(result, o.name)].sum()) for o in result.scene.objects}
    assert area["Centre"] > area["Left"] > area["Right"] > 0


def test_attenuation_clamps_near_and_divides_far(bpy):
    """F1: f_at = (I - ambient) / (I without attenuation - ambient) at the brightest pixel of each sphere."""
    desc = presets.get("attenuation").scene(SIZE)
    on = render_live(desc)
    desc.options.attenuation = False
    off = render_live(desc)
    light = on.scene.lights[0]
    ambient = 0.2 * 0.5  # I_a k_a O_d
    f = {}
    for name in ("Left", "Right"):
        px = brightest(on, name)
        d = np.linalg.norm(np.subtract(light.location, on.passes["Position"][px]))
        f[name] = ((on.rgba[px][0] - ambient) / (off.rgba[px][0] - ambient), d)
    assert f["Left"][0] == pytest.approx(1.0, abs=1e-5)  # near: 1/q > 1, clamped to 1
    near_q = light.c1 + light.c2 * f["Left"][1] + light.c3 * f["Left"][1] ** 2
    assert near_q < 1.0
    far_d = f["Right"][1]
    far_q = light.c1 + light.c2 * far_d + light.c3 * far_d**2
    assert far_q > 2.0
    assert f["Right"][0] == pytest.approx(1.0 / far_q, rel=1e-4)


def test_fog_moves_the_far_sphere_towards_ib_by_its_s(bpy):
    """F2: I' = (1 - S) I + S I_B at one pixel of each sphere, S from its depth (S8)."""
    fogged, clear = presets.get("fog").scene(SIZE), presets.get("fog-off").scene(SIZE)
    for desc in (fogged, clear):
        desc.options.saturation = "none"  # the relation holds before the device clamp
    fogged, clear = render_live(fogged), render_live(clear)
    fog = fogged.scene.fog
    cam, _, forward = frame(fogged.scene.camera)
    S_seen = []
    for name in ("Left", "Centre", "Right"):
        px = brightest(clear, name)
        Z = float(np.dot(fogged.passes["Position"][px] - cam, forward))
        S = float(np.clip(fog.s_a + (Z - fog.z_a) / (fog.z_b - fog.z_a) * (fog.s_b - fog.s_a), 0, 1))
        expected = (1 - S) * clear.rgba[px][:3] + S * np.array(fog.color)
        np.testing.assert_allclose(fogged.rgba[px][:3], expected, atol=1e-5)
        S_seen.append(S)
    assert S_seen[0] < 0.05 < S_seen[1] < S_seen[2]  # the far sphere is the foggiest


def test_two_lights_are_the_sum_of_each_alone(bpy):
    """F3 / S10: multi-light = point-only + spot-only - one ambient term, where nothing saturates."""
    both, point, spot = (render_live(presets.get(n).scene(SIZE)) for n in ("multi-light", "point-only", "spot-only"))
    ambient = np.zeros((*both.rgba.shape[:2], 3))
    for k, ob in enumerate(both.scene.objects):
        m = both.scene.materials[ob.material]
        ambient[both.passes["index"] == k] = np.multiply(both.scene.ambient, np.multiply(m.ka, m.Od))
    ok = (both.rgba[..., 3] > 0) & (both.rgba[..., :3].max(-1) < 1.0)
    assert ok.sum() > 0.9 * (both.rgba[..., 3] > 0).sum()
    summed = point.rgba[..., :3] + spot.rgba[..., :3] - ambient
    assert np.abs(both.rgba[..., :3] - summed)[ok].max() <= 1e-5
    assert np.abs(spot.rgba[..., :3] - ambient)[ok].max() > 0.3  # the spot does light something


def test_normalisation_maps_the_image_maximum_to_one(bpy):
    """S11: normalise divides the whole unclamped image by its maximum; clamp truncates instead."""
    desc = presets.get("saturation").scene(SIZE)
    clamped = render_live(desc)
    desc.options.saturation = "none"
    raw = render_live(desc)
    desc.options.saturation = "normalize"
    normal = render_live(desc)
    covered = raw.rgba[..., 3] > 0
    peak = raw.rgba[..., :3][covered].max()
    assert peak > 1.5  # the lights do saturate
    assert normal.rgba[..., :3][covered].max() == pytest.approx(1.0, abs=1e-7)
    assert max_error(normal.rgba, np.concatenate([raw.rgba[..., :3] / peak, raw.rgba[..., 3:]], -1), covered) < 1e-6
    assert max_error(clamped.rgba, np.clip(raw.rgba, 0, 1), covered) < 1e-6
    assert (clamped.rgba[..., :3][covered] == 1.0).mean() > 0.05


@pytest.fixture
def shading(bpy):
    """The F4 scene rendered, with the reference's view of its polygons."""
    result = render_live(presets.get("shading").scene((384, 192)))
    return result, reference.geometry(result.scene)


def test_flat_shading_is_constant_per_polygon(shading):
    result, _ = shading
    k = [o.name for o in result.scene.objects].index("Left")
    assert result.scene.materials[result.scene.objects[k].material].shading == "flat"
    poly = reference.polygon_mesh(result.scene.objects[k])
    _, owner = poly.triangles
    mask = result.passes["index"] == k
    tri, _ = reference.locate(result.scene, poly, result.passes["Position"][mask].astype(float))  # Blender's points
    faces = owner[tri]
    values = result.rgba[mask][:, 0]
    spreads = [np.ptp(values[faces == f]) for f in np.unique(faces) if (faces == f).sum() > 3]
    assert len(spreads) > 20 and max(spreads) < 1e-6


def test_gouraud_vertex_values_are_the_model_at_the_vertices(shading, bpy):
    """S14: IL Mesh Shading stores, at each vertex, the model evaluated with the S14 vertex normal."""
    result, _ = shading
    scene = build.lab_scene()
    obj = scene.objects["Centre"]
    evaluated = obj.evaluated_get(scene.view_layers[0].depsgraph).data
    stored = np.array([c.color[:3] for c in evaluated.attributes["il_gouraud"].data])
    desc = result.scene
    ob = desc.objects[[o.name for o in desc.objects].index("Centre")]
    assert desc.materials[ob.material].shading == "gouraud"
    poly = reference.polygon_mesh(ob)
    V = vectors.normalize(np.asarray(desc.camera.matrix_world)[:3, 3] - poly.verts)
    expected = illumination.intensity(
        poly.verts, poly.vertex_normals, V, desc.materials[ob.material], desc.lights, desc.ambient, desc.options
    )
    np.testing.assert_allclose(stored, expected, atol=1e-5)
    np.testing.assert_allclose(poly.vertex_normals, polymesh.uv_sphere(*presets.LOW_POLY).vertex_normals, atol=1e-12)


def test_gouraud_misses_the_highlight_phong_shows_inside_a_polygon(shading):
    """The same sphere, Gouraud vs Phong: where the Phong highlight peaks inside a polygon, Gouraud
    (interpolating vertex intensities) is far dimmer; next to the vertices they nearly agree."""
    result, geo = shading
    desc = result.scene
    centre = [o.name for o in desc.objects].index("Centre")
    phong_scene = Scene(**{**desc.__dict__, "materials": {**desc.materials}})
    gouraud_material = desc.materials[desc.objects[centre].material]
    phong_scene.materials[desc.objects[centre].material] = type(gouraud_material)(
        **{**gouraud_material.__dict__, "shading": "per-pixel"}
    )
    phong = reference.render(phong_scene)
    mask = (geo["index"] == centre) & (result.passes["index"] == centre)
    w = np.stack([1 - geo["uv"].sum(-1), geo["uv"][..., 0], geo["uv"][..., 1]], -1)
    inside = mask & (w.min(-1) > 0.1)  # well inside a triangle: away from every vertex and edge
    assert (phong[..., 0] - result.rgba[..., 0])[inside].max() > 0.1
    assert phong[..., 0][mask].max() - result.rgba[..., 0][mask].max() > 0.05  # Gouraud's peak is dimmer
    # Next to a vertex (one barycentric weight above 0.95) both are the model with about that normal.
    near_vertex = mask & (w.max(-1) > 0.95)
    assert near_vertex.sum() > 20
    assert np.median(np.abs(phong[..., 0] - result.rgba[..., 0])[near_vertex]) < 0.02


@pytest.mark.parametrize("name", list(presets.PRESETS))
def test_building_any_preset_twice_leaves_one_copy(bpy, name):
    bpy.ops.illumination_lab.build_slide_scene(preset=name)
    first = {k: len(getattr(bpy.data, k)) for k in ("objects", "meshes", "materials", "lights", "node_groups")}
    bpy.ops.illumination_lab.build_slide_scene(preset=name)
    assert {k: len(getattr(bpy.data, k)) for k in first} == first
