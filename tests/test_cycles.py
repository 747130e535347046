"""The Cycles path: term-matched lights and BSDFs reproduce the local model's terms, and converge to it."""

import math

import numpy as np
import pytest

from illumination_lab.core import metrics, presets, reference
from illumination_lab.core.reflection import phong
from illumination_lab.core.scene import Light
from illumination_lab.renderers import cycles, cycles_settings, eevee
from illumination_lab.renderers.registry import RENDERERS
from support.cycles import away_from_silhouettes, supersampled_reference
from support.stress import STRESS

SIZE = (128, 64)


@pytest.mark.parametrize(
    ("kind", "extra"),
    [
        ("point", {}),
        ("directional", {"direction": (-0.4, 0.6, -0.7)}),
        ("spot", {"direction": (0.3, 1.0, -0.4), "spot_angle": 0.5, "spot_exponent": 6.0}),
    ],
)
def test_one_sample_reproduces_the_diffuse_term_exactly(bpy, kind, extra):
    """One Cycles sample sits at the pixel centre: with one light and no shadows, the term-matched
    render equals f_at I_L k_d O_d (N.L) + ambient of the local model (S4, S7, S12)."""
    desc = presets.get("diffuse-kd").scene(SIZE)
    desc.lights = [
        Light(name="L", type=kind, location=(-2.0, -3.0, 1.5), color=(0.9, 0.8, 0.7), c1=0.2, c2=0.1, c3=0.05, **extra)
    ]
    desc.options.attenuation = True
    result = RENDERERS["cycles-matched"].run(desc, spp=1)
    ref = reference.render(desc)
    m = metrics.errors(result.rgba, ref, away_from_silhouettes(result, desc))
    assert m["pixels"] > 1500
    assert m["max_abs"] < 3e-4  # Cycles' one sample sits 0.0005 px off centre: the gradient times that


@pytest.mark.parametrize("name", ["diffuse-ka", "diffuse-kd", "attenuation"])
def test_term_matched_cycles_converges_to_the_local_model(bpy, name):
    """With shadows and bounces off, RMSE against the pixel-averaged local model falls at least as fast
    as Monte Carlo's 1/sqrt(spp); Cycles' quasi-random (Sobol) samples give about 1/spp here."""
    desc = presets.get(name).scene(SIZE)
    ref = supersampled_reference(desc)
    rmse = {}
    for spp in (4, 16, 64):
        result = RENDERERS["cycles-matched"].run(desc, spp=spp)
        rmse[spp] = metrics.errors(result.rgba, ref, away_from_silhouettes(result, desc))["rmse"]
    assert rmse[16] < 0.005  # the stated sample count
    for lo, hi in ((4, 16), (16, 64)):  # 4x the samples: at most 1/2 the error (MC), measured about 1/4
        assert 0.1 < rmse[hi] / rmse[lo] < 0.55, rmse


def test_phong_exponent_maps_to_beckmann_roughness():
    """The highlight's width first: (R.V)^n is half at R.V = 2^(-1/n), an angle delta from R; (N.H)^n' is
    half there when cos(delta / 2)^n' = 1/2 (H turns half as far as V). Then Walter's match of (N.H)^n',
    alpha = sqrt(2 / (n' + 2)); Cycles squares its roughness input: r = alpha^(1/2)."""

    def roughness(n):
        return phong.MODEL.counterpart.inputs({"n": n})["Roughness"]

    for n in (1.0, 5.0, 20.0, 40.0, 200.0):
        delta = math.acos(2.0 ** (-1.0 / n))
        matched = math.log(0.5) / math.log(math.cos(delta / 2.0))
        assert roughness(n) ** 2 == pytest.approx(math.sqrt(2.0 / (matched + 2.0)), rel=1e-9)
    assert roughness(5.0) > roughness(40.0)  # a larger n is a sharper lobe


def test_settings_are_derived_from_what_the_scene_holds():
    diffuse = cycles_settings.derived_settings(presets.get("diffuse-ka").scene(SIZE), depth=4, spp=16)
    assert diffuse["diffuse_bounces"] == 4 and diffuse["glossy_bounces"] == 0
    assert diffuse["transmission_bounces"] == 0 and not diffuse["caustics_refractive"]
    assert not diffuse["use_light_tree"] and not diffuse["use_denoising"]
    phong = cycles_settings.derived_settings(presets.get("phong-n").scene(SIZE), depth=3, spp=16)
    assert phong["glossy_bounces"] == 3 and phong["caustics_reflective"]  # diffuse, then glossy: a caustic
    assert not phong["caustics_refractive"] and phong["blur_glossy"] == phong["sample_clamp_indirect"] == 0.0
    assert not diffuse["caustics_reflective"]
    principled = cycles_settings.derived_settings(presets.get("principled").scene(SIZE), depth=4, spp=16)
    assert principled["diffuse_bounces"] == principled["glossy_bounces"] == 4  # k_d 0: its diffuse layer's
    many = presets.get("diffuse-ka").scene(SIZE)
    many.lights = many.lights * 8
    assert cycles_settings.derived_settings(many, depth=4, spp=16)["use_light_tree"]


def shadow_edges(desc, P, N, index, band: int = 1) -> np.ndarray:
    """Pixels within `band` of a change of any light's visibility (the shadow outlines)."""
    edge = np.zeros(index.shape, bool)
    hit = index >= 0
    for light in desc.lights:
        seen = np.zeros(index.shape)
        for k in np.unique(index[hit]):
            mask = index == k
            seen[mask] = reference.visibility(desc, P[mask], N[mask], light, own=k)[:, 0]
        change = np.zeros_like(edge)
        change[1:] |= seen[1:] != seen[:-1]
        change[:-1] |= seen[1:] != seen[:-1]
        change[:, 1:] |= seen[:, 1:] != seen[:, :-1]
        change[:, :-1] |= seen[:, 1:] != seen[:, :-1]
        edge |= ~metrics.interior(~change, band)
    return edge


@pytest.mark.parametrize("kind", ["point", "directional"])
def test_osl_shadow_rays_match_the_numpy_blocking_factor(bpy, kind):
    """S16b / Whitted depth 1: the local model times each light's ray-traced visibility, in OSL, equals
    the numpy reference's shadow rays on Blender's own points, away from a 1-pixel band at the edges."""
    desc = presets.get("shadows").scene((256, 128))
    if kind == "directional":
        desc.lights = [Light(name="Sun", type="directional", direction=(-0.5, 0.4, -0.75), color=(0.9, 0.9, 0.9))]
    result = RENDERERS["cycles-local-shadow"].run(desc)
    p = result.passes
    P, N = p["Position"].astype(float), p["Normal"].astype(float)
    shadowed = reference.shade_passes(desc, P, N, p["index"], shadows=True)
    unshadowed = reference.shade_passes(desc, P, N, p["index"])
    covered = result.rgba[..., 3] > 0
    away = covered & ~shadow_edges(desc, P, N, p["index"])
    assert np.abs(result.rgba[..., :3] - shadowed[..., :3])[away].max() <= 1e-5
    in_shadow = away & (np.abs(shadowed - unshadowed)[..., :3].max(-1) > 0.05)
    assert in_shadow.sum() > 100  # the scene really casts shadows, and they are where the reference says
    assert away.sum() > 0.85 * covered.sum()  # the outline band is all that is left out


def test_planar_shadows_cover_the_analytic_projection_of_each_sphere(bpy):
    """S16a: the shadow polygons on the ground are the spheres projected from the point light; their
    region equals the analytic one (ground points whose segment to the light meets a sphere) except in a
    one-pixel band along the outline (tessellation and pixel sampling)."""
    desc = presets.get("shadows").scene((256, 128))
    result = RENDERERS["projected-shadow"].run(desc)
    geo = reference.geometry(desc)
    k = [ob.shape for ob in desc.objects].index("plane")
    ground = geo["index"] == k
    seen = np.ones(ground.shape)
    seen[ground] = reference.visibility(desc, geo["P"][ground], geo["N"][ground], desc.lights[0], own=k)[:, 0]
    analytic = ground & (seen == 0)
    drawn = result.passes["shadow"]
    assert analytic.sum() > 1500
    outline = analytic ^ metrics.interior(analytic, 1)  # the analytic region's own outline
    band = ~metrics.interior(~outline, 1)  # ... widened by one pixel on each side
    disagree = drawn ^ analytic
    assert (disagree & ~band).sum() == 0
    assert disagree.sum() < 0.05 * analytic.sum()
    # The shadow polygons show the ground without the light: I_a k_a O_d of the checker, as S16 says
    # (where Blender's point and the exact one fall in the same checker square).
    shaded = reference.render(desc, shadows=True)
    size = desc.materials[desc.objects[k].material].checker
    same_square = np.all(np.floor(result.passes["Position"][..., :2] / size) == np.floor(geo["P"][..., :2] / size), -1)
    inside = drawn & analytic & ~band & same_square
    assert inside.sum() > 0.9 * analytic.sum() - band.sum()
    assert np.abs(result.rgba[..., :3] - shaded[..., :3])[inside].max() < 1e-4


def node_types(block) -> list[tuple[str, str]]:
    """(idname, operation) of every node of a material or node group."""
    tree = getattr(block, "node_tree", block)
    return [(n.bl_idname, getattr(n, "operation", "")) for n in tree.nodes]


def test_specialised_graph_drops_what_the_material_does_not_use(bpy):
    """k_s = 0 and no fog: the constant graph has no highlight (POWER) and no fog (Camera Data, Mix)
    nodes, while the live group keeps them all, and both render the same image to 1e-6."""
    from support.render import render_live

    desc = presets.get("diffuse-kd").scene(SIZE)
    render_live(desc)
    live_nodes = [t for g in bpy.data.node_groups for t in node_types(g) if "IL" in g.name]
    RENDERERS["nodes"].run(desc)
    for mat in (o.active_material for o in bpy.data.scenes["IL Render"].objects if o.type == "MESH"):
        kinds = node_types(mat)
        assert ("ShaderNodeMath", "POWER") not in kinds
        assert not any(t in ("ShaderNodeCameraData", "ShaderNodeMix", "NodeGroupInput") for t, _ in kinds)
        assert len(kinds) < 40
    assert ("ShaderNodeMath", "POWER") in live_nodes and ("ShaderNodeMix", "") in live_nodes  # the fog
    meshes = {"spheres": "tessellated"}  # the same points (see the next test)
    assert np.abs(render_live(desc, **meshes).rgba - RENDERERS["nodes"].run(desc, **meshes).rgba).max() <= 1e-6


def test_a_spot_that_cannot_reach_an_object_adds_no_nodes_to_its_material(bpy):

    desc = presets.get("spot-only").scene(SIZE)
    spot = desc.lights[0]
    spot.direction = tuple(np.subtract(desc.objects[0].center, spot.location))  # at the left sphere
    spot.spot_angle = 0.12
    RENDERERS["nodes"].run(desc)
    scene = bpy.data.scenes["IL Render"]
    sizes = {o.name: len(o.active_material.node_tree.nodes) for o in scene.objects if o.type == "MESH"}
    assert sizes["Left"] > sizes["Right"] + 10  # the right sphere's material has no light at all
    right = scene.objects["Right"].active_material
    assert ("ShaderNodeVectorMath", "DOT_PRODUCT") not in node_types(right)


@pytest.mark.parametrize("name", ["rgb", "fog", "multi-light", "shadows", "saturation-normalize"])
def test_the_nodes_renderer_equals_the_live_groups(bpy, name):
    from support.render import render_live

    desc = presets.get(name).scene(SIZE)
    # On the same points. Exact spheres are not quite: a constant graph intersects the description's
    # camera, the live groups Blender's, stored in float32 (its lens, its matrix); they lie 7e-6 apart
    # in n = 40 highlights, each inside its own derived bound (tests/test_exact_spheres.py).
    meshes = {"spheres": "tessellated"}
    assert np.abs(RENDERERS["nodes"].run(desc, **meshes).rgba - render_live(desc, **meshes).rgba).max() <= 1e-6


def test_eevee_shadow_maps_agree_with_shadow_rays_away_from_the_edges(bpy):
    """S16b, two-pass Z-buffer: EEVEE's shadow maps on the term-matched scene (diffuse only, so the
    lobes are the slides') match the numpy shadow rays except near shadow outlines, where the depth
    map's resolution, bias and filtering show (half-float output: about 1e-3)."""
    desc = presets.get("shadows").scene((192, 96))
    for m in desc.materials.values():
        m.ks = 0.0
    result = RENDERERS["eevee"].run(desc, spp=4)
    geo = reference.geometry(desc)
    shadowed = reference.render(desc, shadows=True)
    unshadowed = reference.render(desc)
    covered = (result.rgba[..., 3] > 0.99) & (geo["index"] >= 0)
    edges = shadow_edges(desc, geo["P"], geo["N"], geo["index"], band=3)
    away = covered & ~edges & metrics.away_from_edges(geo["index"], geo["index"], band=2)
    diff = np.abs(result.rgba[..., :3] - shadowed[..., :3]).max(-1)
    assert away.sum() > 0.6 * covered.sum()
    assert np.median(diff[away]) < 1e-3
    if eevee.engine_id() != "BLENDER_EEVEE_NEXT":
        # Blender 4.2's EEVEE Next darkens the far ground behind the spheres, shadows on or off
        # (p95 0.19 there, measured): docs/ui.md, Versions. 5.0's EEVEE does not.
        assert np.percentile(diff[away], 99) < 5e-3
    in_shadow = away & (np.abs(shadowed - unshadowed)[..., :3].max(-1) > 0.05)
    assert in_shadow.sum() > 200 and np.median(diff[in_shadow]) < 2e-3  # the shadows are there


def test_eevee_refuses_a_scene_with_more_than_one_light(bpy):
    with pytest.raises(ValueError, match="exactly one light; this scene has 2"):
        RENDERERS["eevee"].run(presets.get("multi-light").scene(SIZE))


def test_derived_settings_lose_nothing_against_cycles_defaults(bpy):
    """The shadows preset path traced with derived settings and with Cycles' defaults at the same depth:
    no more apart than two seeds of the derived settings; less the defaults' two biased filters (glossy
    blur, indirect clamp), their means within 4 standard errors. Caustics off (the rule before the
    benchmark measured it) drops the light the spheres' highlights reflect onto the ground: caught."""
    desc = presets.get("shadows").scene((96, 48))
    derived = cycles_settings.derived_settings(desc, depth=4, spp=32)
    assert derived["caustics_reflective"]  # diffuse and glossy surfaces: diffuse-then-glossy paths exist
    run = lambda settings: cycles.render_cycles(desc, settings=settings).rgba  # noqa: E731
    a, b = run(derived), run({**derived, "seed": 7})
    defaults = {**cycles_settings.cycles_defaults(32), "max_bounces": 4, "seed": 3}
    c = run(defaults)
    unfiltered = run({**defaults, "blur_glossy": 0.0, "sample_clamp_indirect": 0.0, "seed": 9})
    no_caustics = run({**derived, "caustics_reflective": False, "seed": 5})
    covered = a[..., 3] > 0
    noise = metrics.errors(a, b)["rmse"]
    assert noise > 1e-4  # it is a Monte Carlo estimate: two seeds differ
    standard_error = noise / np.sqrt(covered.sum())  # of the mean over the covered pixels
    bias = lambda x: abs(float((x[..., :3] - a[..., :3]).mean(-1)[covered].mean()))  # noqa: E731
    assert metrics.errors(a, c)["rmse"] < 1.5 * noise
    assert metrics.errors(a, unfiltered)["rmse"] < 1.5 * noise
    assert bias(unfiltered) < 4 * standard_error
    assert bias(no_caustics) > 8 * standard_error


def converged(desc, spp: int, depth: int = 4):
    """A converged image of the `cycles` path at fixed samples: the mean of seeds 101 and 102 (a cell's
    halves use 0 to 7), and that mean's own RMSE, rmse(a, b) / 2."""
    fixed = cycles_settings.derived_settings(desc, depth, spp)
    a, b = (cycles.render_cycles(desc, depth=depth, settings={**fixed, "seed": s}) for s in (101, 102))
    return (a.rgba + b.rgba) / 2.0, metrics.errors(a.rgba, b.rgba)["rmse"] / 2.0


def stopped_by_noise(name: str):
    """The deck's `cycles` cell of preset `name` at 96 x 48, at the target it states (default 0.02), checked:
    what it reports reaching is at most the target, and it is what it is: against a converged image of
    2 x 1024 samples (its own noise removed in quadrature), at most 1.25 times the target, and the report
    off by at most a quarter of the target: docs/conventions.md, "Cells stopped by noise", derives both
    allowances. Returns its record."""
    desc = presets.get(name).scene((96, 48))
    target = presets.get(name).cycles_rmse or cycles_settings.TARGET_RMSE
    cell = RENDERERS["cycles"].run(desc, rmse=target)
    reached = cell.settings["sampling"]
    assert reached["reached"] and reached["rmse_estimate"] <= target
    pilot_only = [r["threshold"] for r in reached["rounds"]] == [None]
    assert not pilot_only or reached["samples_mean"] == 2 * cycles_settings.PILOT_SAMPLES
    ref, noise = converged(desc, 1024)
    assert noise < 0.6 * target  # a reference sharp enough to judge the target by
    true = math.sqrt(max(metrics.errors(cell.rgba, ref)["rmse"] ** 2 - noise**2, 0.0))
    assert true <= 1.25 * target, (true, reached)
    assert abs(true - reached["rmse_estimate"]) <= 0.25 * target, (true, reached)
    return reached


def test_the_first_round_aims_to_land_at_its_goal_within_its_bounds():
    """first_threshold inverts its model: a round at the threshold it returns is predicted to reach the e
    that, merged with the pilot, lands at FIRST_GOAL of the target; it never leaves [ceiling / 2, ceiling],
    and a pilot already at the goal gets the ceiling. Later rounds never raise the threshold."""
    s = cycles_settings
    ceiling = s.first_ceiling(0.02)
    assert ceiling == pytest.approx(0.0794, abs=1e-4)
    for pilot in (0.041, 0.0423, 0.0475):  # the deck's noisiest pilots (antialias, blinn-vs-phong, saturation)
        x = s.first_threshold(0.02, pilot)
        e = s.PILOT_RATIO * pilot * (x / ceiling) ** s.RMSE_EXPONENT
        assert ceiling / 2 < x < ceiling
        assert 1 / (1 / e**2 + 1 / pilot**2) ** 0.5 == pytest.approx(s.FIRST_GOAL * 0.02, rel=1e-9)
    assert s.first_threshold(0.02, 0.0165) == ceiling  # above the pilot's margin, below the goal
    assert s.first_threshold(0.02, 0.0345) == ceiling  # rgb's: its model threshold lies above the ceiling
    assert s.first_threshold(0.02, 0.5) == ceiling / 2  # far off: no lower than half the ceiling
    assert s.first_threshold(0.04, 0.0868) == s.first_ceiling(0.04) / 2  # whitted's pilot
    assert s.next_threshold(0.05, 0.0231, 0.0241, 0.02) == 0.05  # a near miss keeps the last threshold


TESTED_CELLS = ("phong-n", "shadows", "fog", "attenuation")  # caustics, a ground, fog on the film, a matte row


@pytest.mark.parametrize("name", TESTED_CELLS)
def test_a_cell_stopped_by_noise_reaches_its_target_against_a_converged_image(bpy, name):
    """The checks of stopped_by_noise; the matte row stops at the pilot, the sphere rows go adaptive."""
    pilot_only = [r["threshold"] for r in stopped_by_noise(name)["rounds"]] == [None]
    if name != "fog":
        assert pilot_only == (name == "attenuation")


@pytest.mark.skipif(not STRESS, reason="make stress: the deck's other presets")
@pytest.mark.parametrize("name", [n for n in presets.SLIDES if n not in TESTED_CELLS])
def test_every_deck_cell_stopped_by_noise_reaches_its_target(bpy, name):
    stopped_by_noise(name)
