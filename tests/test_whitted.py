"""The Whitted tracer (S17-S18) and multisampling (S20): against the local model, closed forms, the slides' counts."""

import copy
import itertools
import math

import numpy as np
import pytest

from illumination_lab.core import illumination, metrics, presets, reference, vectors, whitted
from illumination_lab.core.scene import Light, Material, Object, Options, Scene

SMALL = (48, 32)


@pytest.mark.parametrize("name", list(presets.PRESETS))
def test_depth_1_is_the_local_model_with_shadow_rays(name):
    desc = presets.get(name).scene(SMALL)
    rgba, tally = whitted.render(desc, depth=1)
    np.testing.assert_allclose(rgba, reference.render(desc, shadows=True), atol=1e-6, rtol=0)
    assert tally["rays"]["primary"] == SMALL[0] * SMALL[1]
    assert tally["rays"]["reflection"] == tally["rays"]["refraction"] == 0


@pytest.mark.parametrize("name", ["antialias", "ambient", "intrinsic"])
def test_with_no_occluder_depth_1_is_the_plain_reference(name):
    """The antialias light sits at the eye (S16: then no shadow is seen); T1 and S2 have no lights."""
    desc = presets.get(name).scene(SMALL)
    np.testing.assert_allclose(whitted.render(desc)[0], reference.render(desc), atol=1e-6, rtol=0)


def test_depth_changes_nothing_without_mirrors_or_glass():
    desc = presets.get("shadows").scene(SMALL)
    one, first = whitted.render(desc, depth=1)
    five, deep = whitted.render(desc, depth=5)
    np.testing.assert_array_equal(one, five)
    assert deep["rays"] == first["rays"]


def test_depth_adds_reflections_and_refractions_to_the_whitted_scene():
    """The mirror shows the scene from depth 2; the glass only from depth 3, when the refracted ray has
    crossed the sphere and left it (at depth 2 it ends on the inside of the far wall)."""
    desc = presets.get("whitted").scene(SMALL)
    one, two, three = (whitted.render(desc, depth=d)[0] for d in (1, 2, 3))
    index = reference.geometry(desc)["index"]
    on = {o.name: index == k for k, o in enumerate(desc.objects)}
    change = {name: (np.abs(two - one)[on[name], :3].mean(), np.abs(three - one)[on[name], :3].mean()) for name in on}
    assert change["Mirror"][0] > 0.1 and change["Glass"][0] < 0.03 < 0.1 < change["Glass"][1], change
    for name in ("Matte", "Ground"):
        np.testing.assert_array_equal(three[on[name]], one[on[name]])


# A unit mirror sphere at the origin seen along +Y at height z = -1/2: the ray meets it at
# P = (0, -cos 30, -sin 30), N = P, and S6 mirrors it to R = (0, -cos 60, -sin 60), down onto the ground
# z = -2 at Q. The mirror's own terms are zero, so the pixel is k_r times the ground's local model at Q.
KR = 0.8
GROUND = Material(ka=0.3, kd=0.7, ks=0.4, n=10.0, Od=(0.9, 0.6, 0.3), checker=1.0, Od2=(0.2, 0.2, 0.2))
LAMP = Light(name="L", location=(0.5, -6.0, 2.0), color=(0.9, 0.8, 0.7))


def mirror_scene(background=None) -> Scene:
    return Scene(
        camera=presets.front_camera((8, 8)),
        objects=[
            Object(name="Mirror", material="mirror"),
            Object(name="Ground", material="ground", shape="plane", center=(0.0, 0.0, -2.0), size=20.0),
        ],
        materials={"mirror": Material(ka=0.0, kd=0.0, ks=0.0, kr=KR), "ground": GROUND},
        lights=[LAMP],
        ambient=(0.5, 0.5, 0.5),
        options=Options(),
    )


def test_a_mirror_returns_kr_times_the_analytic_reflected_point():
    desc = mirror_scene()
    P = np.array([0.0, -math.cos(math.pi / 6), -0.5])
    R = np.array([0.0, -0.5, -math.sin(math.pi / 3)])
    np.testing.assert_allclose(whitted.reflect(np.array([[0.0, 1.0, 0.0]]), P[None])[0], R, atol=1e-15)
    start = P + whitted.acne_offset(desc) * P  # the reflected ray leaves from just above the mirror
    Q = start + R * (-2.0 - start[2]) / R[2]
    assert Q[0] == 0.0 and Q[1] == pytest.approx(-math.sqrt(3.0), abs=1e-3)
    expected = illumination.intensity(Q[None], [[0.0, 0.0, 1.0]], -R[None], GROUND, [LAMP], desc.ambient, desc.options)[
        0
    ]
    ray = (np.array([[0.0, -10.0, -0.5]]), np.array([[0.0, 1.0, 0.0]]))
    tally = whitted.Tally(2, 1)
    out = whitted.trace(desc, *ray, depth=2, tally=tally)
    np.testing.assert_allclose(out["colour"][0], KR * expected, atol=1e-12, rtol=0)
    np.testing.assert_allclose(out["P"][0], P, atol=1e-12)
    assert tally.rays() == {"primary": 1, "shadow": 2, "reflection": 1, "refraction": 0}
    np.testing.assert_array_equal(whitted.trace(desc, *ray, depth=1)["colour"], 0.0)  # depth 1: no mirror ray


def test_a_ray_that_leaves_the_scene_returns_the_background():
    """Seen along +Y at z = +1/2 the mirror sends the ray up, into the sky: k_r times the background."""
    bg = (0.2, 0.4, 0.6)
    out = whitted.trace(mirror_scene(), [[0.0, -10.0, 0.5]], [[0.0, 1.0, 0.0]], depth=2, background=bg)
    np.testing.assert_allclose(out["colour"][0], KR * np.array(bg), atol=1e-15)
    miss = whitted.trace(mirror_scene(), [[0.0, -10.0, 0.5]], [[0.0, -1.0, 0.0]], depth=2, background=bg)
    assert miss["index"][0] == -1 and np.array_equal(miss["colour"][0], bg)


def test_refraction_obeys_snells_law():
    rng = np.random.default_rng(7)
    N = vectors.normalize(rng.normal(size=(2000, 3)))
    D = vectors.normalize(rng.normal(size=(2000, 3)))
    D = np.where(vectors.dot(D, N) > 0, -D, D)  # arriving on the side N faces
    eta = rng.uniform(0.4, 1.6, 2000)
    T, ok = whitted.refract(D, N, eta)
    sin_i = np.linalg.norm(np.cross(D, N), axis=-1)
    sin_t = np.linalg.norm(np.cross(T, N), axis=-1)
    np.testing.assert_array_equal(ok, eta * sin_i <= 1.0)
    np.testing.assert_allclose(sin_t[ok], (eta * sin_i)[ok], atol=1e-6)  # n1 sin(i) = n2 sin(t)
    np.testing.assert_allclose(np.linalg.norm(T[ok], axis=-1), 1.0, atol=1e-12)
    assert np.all(vectors.dot(T, N)[ok] <= 0.0)  # into the far side
    np.testing.assert_allclose(np.sum(T * np.cross(D, N), axis=-1)[ok], 0.0, atol=1e-12)  # in the plane of D, N
    T1, _ = whitted.refract(D, N, 1.0)
    np.testing.assert_allclose(T1, D, atol=1e-12)  # eta = 1 (a plane's thin sheet): straight on


@pytest.mark.parametrize("ior", [1.33, 1.5, 2.4])
def test_total_internal_reflection_exactly_past_the_critical_angle(ior):
    critical = math.asin(1.0 / ior)
    angles = critical + np.array([-1e-9, -1e-12, 1e-12, 1e-9])
    D = np.stack([np.sin(angles), np.zeros(4), -np.cos(angles)], axis=-1)  # leaving glass through N = +Z
    _, ok = whitted.refract(D, np.tile([0.0, 0.0, 1.0], (4, 1)), ior)
    np.testing.assert_array_equal(ok, [True, True, False, False])


@pytest.mark.parametrize(("offset", "refracts"), [(-1e-6, True), (1e-6, False)])
def test_the_tracer_skips_the_refraction_ray_on_total_internal_reflection(offset, refracts):
    """From inside a glass sphere, a ray along +Y at height h meets the surface at sin(i) = h."""
    glass = Material(ka=0.0, kd=0.0, ks=0.0, kr=0.1, kt=0.9, ior=1.5)
    desc = Scene(camera=presets.front_camera((4, 4)), objects=[Object(name="G", material="g")], materials={"g": glass})
    tally = whitted.Tally(2, 0)
    whitted.trace(desc, [[0.0, 0.0, 1 / 1.5 + offset]], [[0.0, 1.0, 0.0]], depth=2, tally=tally)
    assert tally.rays()["refraction"] == int(refracts) and tally.total_internal_reflection == int(not refracts)
    assert tally.rays()["reflection"] == 1  # the mirror ray is cast either way


def test_a_sphere_seen_from_inside_stands_between_its_wall_and_the_light():
    """A ray inside a sphere meets its far wall facing the light behind it (L.N > 0): the shadow ray is
    cast and the sphere itself blocks it. From outside, the same point faces away from that light."""
    desc = Scene(
        camera=presets.front_camera((4, 4)),
        objects=[Object(name="G", material="g")],
        materials={"g": Material(ka=0.0, kd=1.0, ks=0.0)},
        lights=[Light(name="L", location=(0.0, -10.0, 0.0))],
        options=Options(specular=False),
    )
    tally = whitted.Tally(1, 1)
    out = whitted.trace(desc, [[0.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]], tally=tally)
    np.testing.assert_allclose(out["P"][0], [0.0, 1.0, 0.0], atol=1e-15)
    assert tally.rays()["shadow"] == 1 and np.array_equal(out["colour"][0], np.zeros(3))
    lit = whitted.trace(desc, [[0.0, -5.0, 0.0]], [[0.0, 1.0, 0.0]])  # the near wall, from outside: lit
    np.testing.assert_allclose(lit["colour"][0], 1.0, atol=1e-12)


@pytest.mark.parametrize("depth", [1, 2, 3, 4, 5])
def test_ray_counts_obey_the_slides_bounds_per_pixel(depth):
    """S17: a binary tree of depth n has at most 2^(d-1) rays at level d, 2^n - 1 in all; each hit casts at
    most one shadow ray per light: m 2^(d-1) from level d (the slides' m 2^(n-1) is the deepest level)."""
    desc = presets.get("whitted").scene(SMALL)
    m = len(desc.lights)
    record = whitted.render(desc, depth=depth, spp=2, min_weight=0.0)[1]
    spent, bounds = record["max_per_sample"], record["bounds_per_sample"]
    assert record["samples"] == record["rays"]["primary"] == 2 * SMALL[0] * SMALL[1]
    assert spent["rays"] <= bounds["rays"] == 2**depth - 1
    assert spent["shadow"] <= bounds["shadow"] == m * (2**depth - 1)
    for d, (used, bound) in enumerate(zip(spent["per_level"], bounds["per_level"], strict=True), 1):
        assert used["rays"] <= bound["rays"] == 2 ** (d - 1)
        assert used["shadow"] <= bound["shadow"] == m * 2 ** (d - 1)
    if depth == 1:
        assert spent == {"rays": 1, "shadow": m, "per_level": [{"rays": 1, "shadow": m}]}
    else:
        assert spent["per_level"][1]["rays"] == 2  # the glass spawns both a mirror and a refracted ray
    if depth in (2, 3):
        # On the glass every ray of the first levels hits and casts its shadow ray: measured 3 at depth 2
        # and 5 at depth 3, more than m 2^(n-1) = 2 and 4, within m (2^n - 1) = 3 and 7.
        assert spent["shadow"] == {2: 3, 3: 5}[depth] > bounds["shadow_slides"]


def test_the_adaptive_stop_cuts_rays_below_the_weight():
    desc = presets.get("whitted").scene(SMALL)
    full, kept = whitted.render(desc, depth=4, min_weight=0.0), whitted.render(desc, depth=4, min_weight=0.05)
    assert full[1]["skipped"]["below_min_weight"] == 0 < kept[1]["skipped"]["below_min_weight"]
    assert kept[1]["rays"]["reflection"] < full[1]["rays"]["reflection"]
    # The glass's mirror ray (k_r = 0.1) is cut from its second bounce on: a path weight of 0.01 or less.
    assert np.abs(kept[0] - full[0])[..., :3].max() < 0.05
    np.testing.assert_array_equal(whitted.render(desc, depth=4, min_weight=1.0)[0], whitted.render(desc)[0])


def test_a_deep_tree_ends_where_its_rays_leave_or_fade():
    """Depth 64 on F5: every path escapes to the sky or falls below min_weight within a few levels."""
    record = whitted.render(presets.get("whitted").scene(SMALL), depth=64)[1]
    assert len(record["per_level"]) == len(record["bounds_per_sample"]["per_level"]) < 10
    assert record["skipped"]["below_min_weight"] > 0


def scaled(desc: Scene, s: float) -> Scene:
    out = copy.deepcopy(desc)
    m = np.array(out.camera.matrix_world)
    m[:3, 3] *= s
    out.camera.matrix_world = tuple(map(tuple, m))
    out.camera.clip_start *= s
    for ob in out.objects:
        ob.center, ob.radius, ob.size = tuple(s * c for c in ob.center), ob.radius * s, ob.size * s
    for mat in out.materials.values():
        mat.checker *= s
    for light in out.lights:
        light.location = tuple(s * c for c in light.location)
    return out


@pytest.mark.parametrize("s", [1e-3, 1e3])
def test_the_acne_offset_follows_the_scene_scale(s):
    """Scaling the whole scene changes no direction, so the image is the same: shadow, mirror and glass
    rays start the same fraction of the scene off their surfaces, and no surface hits itself."""
    desc = presets.get("whitted").scene(SMALL)
    assert whitted.acne_offset(scaled(desc, s)) == pytest.approx(s * whitted.acne_offset(desc))
    one, big = whitted.render(desc, depth=3), whitted.render(scaled(desc, s), depth=3)
    np.testing.assert_allclose(big[0], one[0], atol=1e-6, rtol=0)
    assert big[1]["rays"] == one[1]["rays"]


def test_no_shadow_acne_on_lit_surfaces():
    """Every shadow ray from a lit point of a lone sphere or of the bare ground reaches the light."""
    for objects in ([Object(name="S", material="m")], [Object(name="P", material="m", shape="plane", size=30.0)]):
        desc = Scene(
            camera=presets.look_at((0.0, -6.0, 4.0), (0.0, 0.0, 0.0), (96, 96)),
            objects=objects,
            materials={"m": Material(ka=0.0, kd=1.0)},
            lights=[Light(name="L", location=(3.0, -2.0, 5.0))],
            options=Options(specular=False, saturation="none"),
        )
        rgba = whitted.render(desc)[0]
        np.testing.assert_allclose(rgba, reference.render(desc), atol=1e-6, rtol=0)  # no pixel lost its light


# --- multisampling (S20) ------------------------------------------------------------------------------

AA_SIZE = (96, 64)


@pytest.fixture(scope="module")
def antialias():
    """The F6 scene, its 256-spp render (a seed no test uses) and its silhouette band."""
    desc = presets.get("antialias").scene(AA_SIZE)
    truth = whitted.render(desc, spp=256, sampling="stratified", seed=12345)[0]
    index = reference.geometry(desc)["index"]
    band = np.zeros(index.shape, bool)
    for k in np.unique(index):  # both sides of every outline, the ground's far edge included
        band |= (index == k) & ~metrics.interior(index == k)
    return desc, truth, band


def rmse(a, b, mask) -> float:
    return float(np.sqrt(np.mean((a[..., :3] - b[..., :3])[mask] ** 2)))


def test_subpixel_samples_fill_the_pixel():
    assert whitted.grid(1) == (1, 1) and whitted.grid(16) == (4, 4) and whitted.grid(8) == (2, 4)
    assert whitted.subpixel((4, 2), 1, "regular", 0, 0) == (0.5, 0.5)  # one sample: the pixel centre
    regular = np.array([whitted.subpixel((4, 2), 4, "regular", 0, s) for s in range(4)])
    np.testing.assert_array_equal(regular, [[0.25, 0.25], [0.75, 0.25], [0.25, 0.75], [0.75, 0.75]])
    cells = np.array([np.stack(whitted.subpixel((64, 64), 16, "stratified", 3, s)) for s in range(16)])
    strata = np.floor(cells * 4).astype(int)  # (sample, axis, H, W): which stratum each sample fell in
    for s in range(16):
        r, c = divmod(s, 4)
        assert (strata[s, 0] == c).all() and (strata[s, 1] == r).all()
    again = [np.stack(whitted.subpixel((64, 64), 16, "stratified", 3, s)) for s in range(16)]
    np.testing.assert_array_equal(cells, again)  # seeded per sample: the same draw every time


def test_multisampled_renders_reproduce_and_do_not_depend_on_chunking(antialias, monkeypatch):
    desc = antialias[0]
    a = whitted.render(desc, spp=8, sampling="stratified", seed=5)[0]
    monkeypatch.setattr(whitted, "CHUNK_RAYS", 1000)  # one sample pass per chunk
    np.testing.assert_array_equal(whitted.render(desc, spp=8, sampling="stratified", seed=5)[0], a)
    assert np.abs(whitted.render(desc, spp=8, sampling="stratified", seed=6)[0] - a).max() > 0.01


@pytest.mark.parametrize("sampling", whitted.SAMPLINGS)
def test_aliasing_error_falls_as_spp_grows(antialias, sampling):
    desc, truth, band = antialias
    errors = [rmse(whitted.render(desc, spp=spp, sampling=sampling)[0], truth, band) for spp in (1, 4, 16, 64)]
    assert all(b < 0.75 * a for a, b in itertools.pairwise(errors)), errors
    assert errors[-1] < 0.004


def test_stratified_beats_regular_as_samples_grow(antialias):
    """Measured on the silhouette band: the 2 x 2 grid wins at 4 spp (for an edge of generic slope the grid's
    error is 1/sqrt(12) k^-1.5 against jitter's 1/sqrt(6) k^-1.5, k = sqrt(spp)), they tie at 16, and from
    64 on stratified wins: the grid's error stays k^-1 on edges along its rows and columns (the horizon,
    the checker's near-horizontal lines), where jitter's falls as k^-1.5."""
    desc, truth, band = antialias
    ratio = {}
    for spp in (4, 16, 64):
        regular = rmse(whitted.render(desc, spp=spp, sampling="regular")[0], truth, band)
        ratio[spp] = rmse(whitted.render(desc, spp=spp, sampling="stratified")[0], truth, band) / regular
    assert ratio[4] > 1.1 and 0.8 < ratio[16] < 1.2 and ratio[64] < 0.85, ratio


def test_polygon_mirrors_and_glass_trace_like_the_exact_spheres():
    """Meshes take part in every kind of ray; bounces use the polygons' own normals, so a 32 x 16 mesh
    shows a faceted copy of the exact sphere's reflection and refraction."""
    desc = presets.get("whitted").scene(SMALL)
    exact = whitted.render(desc, depth=3)[0]
    for ob in desc.objects[:2]:  # the mirror and the glass
        ob.shape, ob.segments, ob.rings = "mesh", 32, 16
    faceted, record = whitted.render(desc, depth=3)
    assert record["rays"]["reflection"] > 0 and record["rays"]["refraction"] > 0
    d = np.abs(faceted - exact)[..., :3].max(-1)
    assert np.median(d[exact[..., 3] > 0]) < 1e-3 and 0.05 < d.max() < 1.0


def test_the_node_path_multisamples_f6_over_the_whole_pixel(bpy, antialias):
    """nodes --spp N: Cycles averages N samples over each pixel and converges to the tracer's 256-spp image."""
    from support.render import render_live

    desc, truth, band = antialias
    np.testing.assert_array_equal(render_live(desc, spp=1).rgba, render_live(desc).rgba)  # 1 spp: unchanged
    runs = {spp: render_live(desc, spp=spp) for spp in (1, 4, 16, 64)}
    errors = [rmse(r.rgba, truth, band) for r in runs.values()]
    assert all(b < 0.75 * a for a, b in itertools.pairwise(errors)), errors
    assert errors[-1] < 0.004
    assert runs[64].settings["samples"] == 64 and runs[64].settings["filter_width"] == 1.0
    # 1 spp is the pixel centre: the same image as the tracer's (to the 256 x 128 sphere tessellation).
    centre = whitted.render(desc)[0]
    assert np.mean(np.abs(runs[1].rgba - centre)[..., :3].max(-1) > 1e-3) < 0.01


def test_render_cli_writes_the_tracers_exr_with_ray_counts(tmp_path):
    import json
    import subprocess
    import sys
    from pathlib import Path

    from illumination_lab.core import exr

    script = Path(__file__).resolve().parents[1] / "samples" / "render.py"
    out = tmp_path / "w.exr"
    args = ["--preset", "whitted", "--renderer", "whitted", "--depth", "3", "--spp", "4", "--size", "48", "32"]
    run = subprocess.run([sys.executable, str(script), *args, "--out", str(out)], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    record = json.loads(out.with_suffix(".json").read_text())
    settings = record["render"]
    assert settings["depth"] == 3 and settings["spp"] == 4 and settings["pixel_sampling"] == "stratified"
    assert settings["rays"]["primary"] == 4 * 48 * 32 and settings["rays"]["reflection"] > 0
    assert settings["max_per_sample"]["rays"] <= 7 and record["render_seconds"] > 0
    again = whitted.render(Scene.from_dict(record), depth=3, spp=4, sampling="stratified")[0]
    np.testing.assert_array_equal(exr.read(out), again)  # the JSON recomputes the image exactly


# The Cycles counterpart (renderers.cycles.whitted) on the F5 scene without the two terms
# Cycles cannot match ray for ray: Phong highlights (a Beckmann lobe there, issue 6) and the ambient
# emission, which Cycles also collects where the last bounce lands (docs/whitted.md). What is left is the
# reflected and refracted geometry, lit by the same lights with the same shadows.
@pytest.mark.parametrize("depth", [1, 2, 3])
def test_cycles_counterpart_shows_the_same_mirror_and_glass_at_equal_depth(bpy, depth):
    from illumination_lab.renderers.cycles import whitted as render_cycles_whitted

    desc = presets.get("whitted").scene((96, 64))
    desc.ambient = (0.0, 0.0, 0.0)
    for m in desc.materials.values():
        m.ks = 0.0
    cycles = render_cycles_whitted(desc, depth=depth, spp=64)
    assert cycles.settings["max_bounces"] == depth - 1 and cycles.settings["diffuse_bounces"] == 0
    ours = whitted.render(desc, depth=depth, spp=64, sampling="stratified")[0]
    flat = whitted.render(desc, depth=1, spp=64, sampling="stratified")[0]
    index = reference.geometry(desc)["index"]
    names = [o.name for o in desc.objects]
    for name, bound in (("Mirror", 0.005), ("Glass", 0.012)):
        inside = metrics.interior(index == names.index(name), 2)  # the mirror's and the glass's own pixels
        diff = np.abs(cycles.rgba - ours)[..., :3][inside].mean()
        shown = np.abs(ours - flat)[..., :3][inside].mean()  # what the depth adds there
        assert diff < bound, (name, diff)
        assert shown == 0.0 if depth == 1 else shown > 5 * diff  # measured 9x to 35x
