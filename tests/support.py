"""Helpers the tests share: node renders beside their references and the derived bound, silhouette
masks; for the reflection models' tests (tests/test_model_*.py), directions from angles, a model's factor
pi f (N.L), scenes of one model, the light-group probe of the edge cases and the comparison of an exact
counterpart's Cycles render with the numpy reference on its own passes (the directional albedo is
core/energy.py's); the check of Cycles' sphere primitives against the exact spheres; and the Hypothesis
strategies that draw random scenes."""

import copy
import math

import numpy as np
from hypothesis import strategies as st

from illumination_lab.core import bounds, presets, proxy, reference
from illumination_lab.core.camera import frame
from illumination_lab.core.metrics import interior  # noqa: F401  (re-exported for the tests)
from illumination_lab.core.reflection.directions import Directions
from illumination_lab.core.scene import Camera, Fog, Light, Material, Object, Options, Scene
from illumination_lab.renderers.emission import render_nodes
from illumination_lab.renderers.registry import RENDERERS


def render_live(desc, **options):
    """The node path through the live groups (the panel's), read back with describe()."""
    return render_nodes(desc, graphs="live", **options)


# The node path as the live groups (what the panel edits) and as what the `nodes` renderer ships.
NODE_PATHS = {"live": render_live, "shipped": RENDERERS["nodes"].run}


def render_nodes_in_place(bpy=None):
    """Render the lab scene as it is now (after an edit), without rebuilding it (needs bpy imported)."""
    from illumination_lab.addon import build, describe
    from illumination_lab.renderers.passes import render_passes
    from illumination_lab.renderers.result import Result

    scene = build.lab_scene()
    passes, seconds = render_passes(scene)
    return Result(passes.pop("rgba"), describe.describe(scene), {"build": 0.0, "render": seconds}, {}, passes)


def renumbered(index: np.ndarray, names: list[str], desc: Scene) -> np.ndarray:
    """An object-index pass that numbers the objects `names` renumbered to `desc.objects`, matched by
    name; -1 where no object is."""
    order = [o.name for o in desc.objects]
    return np.array([order.index(n) for n in names] + [-1])[index]


def in_order_of(result, desc: Scene) -> np.ndarray:
    """A node render's object-index pass renumbered to `desc.objects` (the live path numbers the
    read-back's objects, sorted by name; the shipped path `desc`'s own)."""
    return renumbered(result.passes["index"], [o.name for o in result.scene.objects], desc)


def model_on_passes(desc: Scene, passes: dict, names: list[str]) -> np.ndarray:
    """The numpy model of `desc` on a render's Position and Normal passes, its object index numbering
    the objects `names`."""
    P, N = passes["Position"].astype(float), passes["Normal"].astype(float)
    return reference.shade_passes(desc, P, N, renumbered(passes["index"], names, desc))


def node_and_references(desc: Scene, path: str = "live"):
    """(node result, reference on Blender's passes, analytic reference, mask of pixels the node path covered).

    Both references are of the input description `desc`, never of what Blender reads back, so a mistake
    made on both sides of build and describe cannot cancel out."""
    result = NODE_PATHS[path](copy.deepcopy(desc))
    return result, shade_passes_of(desc, result), reference.render(desc), result.rgba[..., 3] > 0


def light_of(desc: Scene, name: str) -> Light:
    return next(li for li in desc.lights if li.name == name)


def max_error(a: np.ndarray, b: np.ndarray, mask: np.ndarray) -> float:
    return float(np.abs(a[..., :3] - b[..., :3])[mask].max())


def shade_passes_of(desc: Scene, result) -> np.ndarray:
    """The reference of `desc` on the passes of a node render `result` (objects matched by name)."""
    return model_on_passes(desc, result.passes, [o.name for o in result.scene.objects])


def passes_bound(result, desc: Scene | None = None):
    """The derived interval of each pixel of a node render over its own passes (core/bounds.py), for the
    description `desc` (the input description; by default the result's own, for the live groups the
    scene read back), its objects matched by name."""
    desc = desc or result.scene
    p = result.passes
    P, N = p["Position"].astype(float), p["Normal"].astype(float)
    return bounds.passes_bound(desc, P, N, in_order_of(result, desc))


def assert_within_bound(result, desc: Scene | None = None) -> float:
    """Assert every covered pixel of a node render lies in its derived interval; return the largest share
    of the bound an error takes (bounds.share)."""
    desc = desc or result.scene
    bound = passes_bound(result, desc)
    covered = result.rgba[..., 3] > 0
    rgb = result.rgba[..., :3].astype(float)
    outside = ((rgb < bound.lo) | (rgb > bound.hi)) & covered[..., None]
    if outside.any():
        y, x, c = np.argwhere(outside)[0]
        raise AssertionError(
            f"{int(outside.sum())} values outside the derived bound; first at pixel ({x}, {y}) channel {c}: "
            f"{rgb[y, x, c]!r} not in [{bound.lo[y, x, c]!r}, {bound.hi[y, x, c]!r}]"
        )
    return bounds.share(bound, shade_passes_of(desc, result)[..., :3].astype(float), rgb, covered)


# -- BRDF configurations: (N, L, V) from angles, in a tilted frame --------------------------------

DEG = math.pi / 180.0


# Cycles' one sample a pixel lies within half its narrowest box filter (0.01 px) of the pixel centre.
SAMPLE_OFFSET = 0.005
UNIT = 2.0**-24  # float32's unit roundoff


def primitive_surface_bound(desc: Scene, ob) -> float:
    """How far a point Cycles' float32 intersection writes may lie off the exact sphere: the hit o + t d is
    formed from the camera at o (t <= |o - C| + r), d a float32 unit vector (1 u relative, times t), t from a
    float32 quadratic (4 u of t), the sum and the pass's float32 store (1 u of |P| each, |P| <= |C| + r), and
    Cycles' float32 copies of C and r and of the ray moved to the object (1 u of |C| + r, 1 u of t), and the
    check's |P - C| in float64; 8 u of (t + |P|) covers them with margin (docs/conventions.md)."""
    reach = np.linalg.norm(frame(desc.camera)[0] - ob.center) + ob.radius
    return 8.0 * UNIT * (reach + np.linalg.norm(ob.center) + ob.radius)


def pixel_rays(camera: Camera):
    """Each pixel centre's ray in Cycles' camera space: origin (H, W, 3), unit direction (H, W, 3), and how
    far one pixel spans at depth z (pitch z for a perspective camera, pitch for an orthographic one)."""
    a, b, pitch = proxy.pixel_centres(camera)
    if camera.type == "ORTHO":
        origin = np.concatenate([a * pitch, b * pitch, np.zeros_like(a)], axis=-1)
        return origin, np.broadcast_to([0.0, 0.0, 1.0], origin.shape), lambda z: pitch
    q = np.concatenate([a * pitch, b * pitch, np.ones_like(a)], axis=-1)
    return np.zeros_like(q), q / np.linalg.norm(q, axis=-1, keepdims=True), lambda z: pitch * z


def check_primitives(result, outlines: bool = True) -> int:
    """Every pixel Cycles shows on a sphere primitive is the exact sphere's point, on a ray through the
    pixel's centre: on the surface and with the radial normal to the float32 bound above, and projecting
    to within SAMPLE_OFFSET px of the centre (plus that bound in pixels: the stored point's own error).
    Coverage is the analytic coverage on every pixel but those showing a sphere left a mesh: with
    `outlines`, wherever the centre's ray passes farther than 2 SAMPLE_OFFSET px from a sphere's outline
    (the sample lies up to sqrt(2) SAMPLE_OFFSET px off the centre, and a ray's distance from the sphere's
    centre moves by at most its own displacement, one pixel being span(depth) at the closest approach);
    else one pixel in from every edge of the reference's image. Returns the pixels checked on primitives."""
    desc = result.scene
    shown = np.where(result.rgba[..., 3] > 0, result.passes["index"], -1)
    expected = reference.geometry(desc)["index"]
    origin, d, span = pixel_rays(desc.camera)
    a, b, pitch = proxy.pixel_centres(desc.camera)
    ortho = desc.camera.type == "ORTHO"
    rims, meshes, checked = np.zeros(shown.shape, bool), [], 0
    for k, ob in enumerate(desc.objects):
        if ob.shape != "sphere":
            continue
        c = proxy.camera_point(desc.camera, ob.center) - origin
        along = np.sum(c * d, axis=-1)
        miss = np.linalg.norm(c - along[..., None] * d, axis=-1) - ob.radius  # the centre ray outside the rim
        rims |= np.abs(miss) <= 2.0 * SAMPLE_OFFSET * span(along)
        if ob.name not in result.settings["sphere_primitives"]:
            meshes.append(k)
            continue
        on = shown == k
        P = result.passes["Position"][on].astype(float)
        N = result.passes["Normal"][on].astype(float)
        bound = primitive_surface_bound(desc, ob)
        assert np.all(np.abs(np.linalg.norm(P - ob.center, axis=-1) - ob.radius) <= bound), ob.name
        assert np.all(np.linalg.norm(N - (P - ob.center) / ob.radius, axis=-1) <= bound / ob.radius + 4 * UNIT)
        if on.any():
            seen = np.stack([proxy.camera_point(desc.camera, p) for p in P])
            scale = pitch if ortho else seen[:, 2] * pitch
            off_x = np.abs(seen[:, 0] / scale - a[on][:, 0])
            off_y = np.abs(seen[:, 1] / scale - b[on][:, 0])
            assert np.all(np.maximum(off_x, off_y) <= SAMPLE_OFFSET + bound / scale), ob.name
        checked += int(on.sum())
    judged = ~np.isin(shown, meshes) & ~np.isin(expected, meshes)
    if outlines:
        judged &= ~rims
    else:
        padded = np.pad(expected, 1, mode="edge")
        h, w = expected.shape
        judged &= np.all([padded[y : y + h, x : x + w] == expected for y in range(3) for x in range(3)], axis=0)
    differ = (shown != expected) & judged
    assert not differ.any(), f"{int(differ.sum())} pixels show another object, first at {tuple(np.argwhere(differ)[0])}"
    return checked


def rotation(axis, angle) -> np.ndarray:
    """Rodrigues' rotation matrix."""
    k = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K


TILT = rotation((0.3, -0.8, 0.5), 0.9)  # configurations are set up around a tilted normal, not z


def directions_at(theta_i, phi_i, theta_o, phi_o, frame=TILT) -> Directions:
    """N, L, V for polar angles theta and azimuths phi (radians) of L and V about N."""

    def polar(t, p):
        return frame @ np.array([math.sin(t) * math.cos(p), math.sin(t) * math.sin(p), math.cos(t)])

    return Directions(frame @ np.array([0.0, 0.0, 1.0]), polar(theta_i, phi_i), polar(theta_o, phi_o))


# (theta_i, phi_i, theta_o, phi_o) in degrees: forward and backward scattering, a right angle between the
# planes, L or V along N (phi undefined there), grazing, and N.L < 0; theta_o <= 90 throughout.
CONFIGURATIONS = [
    (30, 0, 60, 0),
    (60, 10, 60, 10),
    (45, 0, 20, 180),
    (70, 0, 30, 90),
    (20, 0, 75, 130),
    (0, 0, 50, 40),
    (0, 0, 50, 200),
    (40, 30, 0, 0),
    (40, 30, 0, 250),
    (85, 0, 88, 10),
    (89.9, 5, 89.5, 0),
    (100, 0, 30, 0),
]


def random_directions(n: int = 4000, seed: int = 5) -> tuple[Directions, Directions]:
    """Random unit N, L, V, and the same with L and V swapped (for reciprocity)."""
    rng = np.random.default_rng(seed)
    unit = [v / np.linalg.norm(v, axis=-1, keepdims=True) for v in rng.normal(size=(3, n, 3))]
    return Directions(*unit), Directions(unit[0], unit[2], unit[1])


# -- one model at one shading point, and rows of spheres of one model ----------------------------

Z = np.array([0.0, 0.0, 1.0])  # the normal N of every configuration
ORIGIN, UP = (0.0, 0.0, 0.0), (0.0, 0.0, 1.0)
COLOUR = np.array([0.8, 0.5, 0.2])  # a term colour k_s O_s with three different channels
ERROR = 1.0e-5  # what the tests allow core/energy.py's albedo: 4 times the worst it measured there
# Behind and above the three spheres: their lit and seen rims have L.V near -1, where Schlick's
# (1 - V.H)^5 lifts F to up to 10 F0 at F0 = 0.04, so a Fresnel comparison is one of substance.
RIM_LIGHT = Light(name="Rim", type="point", location=(0.0, 4.0, 3.0), color=(1.0, 1.0, 1.0))


def direction(theta, phi=0.0):
    """The unit vector at polar angle theta from N = +Z and azimuth phi."""
    theta, phi = np.broadcast_arrays(np.asarray(theta, float), np.asarray(phi, float))
    return np.stack([np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi), np.cos(theta)], axis=-1)


def in_plane(degrees: float) -> tuple[float, float, float]:
    """The unit vector at `degrees` from N = +z in the x-z plane, towards +x when positive."""
    return tuple(float(x) for x in direction(math.radians(degrees)))


def factor(model, L, V, params, N=Z):
    """The model's term for a unit colour and a unit light, pi f (N.L) (docs/conventions.md), per direction."""
    L, V = np.broadcast_arrays(np.asarray(L, float), np.asarray(V, float))
    return model.numpy(Directions(np.broadcast_to(N, L.shape), L, V), np.ones(3), params)[..., 0]


def at(model, L, V, n: float, N=UP) -> np.ndarray:
    """The model's value at one shading point, for a unit light and the term colour COLOUR."""
    d = Directions(*(np.array([v], float) for v in (N, L, V)))
    return model.numpy(d, COLOUR, {"n": n})[0]


def three_spheres(
    specular: str, params: list[dict], Os=None, ks: float = 0.8, size=(96, 48), specular_only: bool = True
) -> Scene:
    """The slides' three spheres under their point light (T4's k_a = k_d = 0.4), no saturation (a normalised
    lobe peaks far above 1), each with `specular` at its own parameters and k_s; specular only (no ambient,
    no diffuse) unless told; through the gate, as every entry point reads it."""
    desc = presets.get("phong-n").scene(size)
    desc.options.ambient = desc.options.diffuse = not specular_only
    desc.options.saturation = "none"
    for k, (m, p) in enumerate(zip(desc.materials.values(), params, strict=True)):
        m.specular, m.params, m.ks = specular, dict(p), ks
        m.Os = (Os or [(1.0, 1.0, 1.0)] * 3)[k]
    return Scene.from_dict(desc.to_dict())


def row(specular: str, ns, size=(96, 48)) -> Scene:
    """The phong-n row (T4's k_a, k_d, k_s) with each sphere's specular term by `specular` at its n."""
    return three_spheres(specular, [{"n": float(n)} for n in ns], size=size, specular_only=False)


def bump_correction_free(desc: Scene, P: np.ndarray, N: np.ndarray, index: np.ndarray) -> np.ndarray:
    """The pixels where Cycles' bump map correction (on by default; ensure_valid_specular_reflection in
    kernel/closure/bsdf_util.h) leaves a glossy closure's normal as the Normal pass has it.

    Cycles raises N towards the triangle's normal Ng where the mirror direction R = 2 (N.V) N - V has
    Ng.R < min(0.9 Ng.V, 0.01). With delta the angle between N and Ng, Ng.V <= N.V + delta and
    N.Ng = cos delta, so Ng.R >= N.V (2 cos delta - 1) - delta, which is at least 0.01 wherever
    N.V >= (0.01 + delta) / (2 cos delta - 1). A sphere's interpolated normal lies within one step of its
    latitude-longitude grid of its triangle's normal: delta <= max(2 pi / segments, pi / rings)."""
    eye = frame(desc.camera)[0]
    V = eye - P
    V /= np.maximum(np.linalg.norm(V, axis=-1, keepdims=True), 1e-300)
    NV = np.sum(N * V, axis=-1)
    free = np.zeros(index.shape, bool)
    for k, ob in enumerate(desc.objects):
        delta = max(2.0 * math.pi / ob.segments, math.pi / ob.rings)
        free |= (index == k) & ((0.01 + delta) / (2.0 * math.cos(delta) - 1.0) <= NV)
    return free


def assert_exact_in_cycles(desc: Scene, passes: dict, rgba: np.ndarray) -> dict:
    """Every covered pixel of a one-sample `cycles-matched` render (where the bump map correction is not at
    work) lies in bounds.cycles_bound of the numpy reference on the render's own passes; returns what was
    measured: pixels, the largest error (absolute, and relative where the value exceeds 1e-3), the
    largest share of the bound (bounds.share) where the value exceeds 1e-6, and the brightest value.
    (Below that, where the lobe's exp underflows, Cycles may flush to 0 a value of 1e-37 whose interval
    is a few float32 minimums wide: inside the bound, at a large share of a meaningless room.)"""
    P, N, index = passes["Position"].astype(float), passes["Normal"].astype(float), passes["index"]
    bound = bounds.cycles_bound(desc, P, N, index)
    ref = reference.shade_passes(desc, P, N, index)[..., :3].astype(float)
    mask = (rgba[..., 3] > 0) & bump_correction_free(desc, P, N, index)
    rgb = rgba[..., :3].astype(float)
    outside = ((rgb < bound.lo) | (rgb > bound.hi)) & mask[..., None]
    if outside.any():
        y, x, c = np.argwhere(outside)[0]
        raise AssertionError(
            f"{int(outside.sum())} values outside the Cycles bound; first at pixel ({x}, {y}) channel {c}: "
            f"{rgb[y, x, c]!r} not in [{bound.lo[y, x, c]!r}, {bound.hi[y, x, c]!r}]"
        )
    err = np.abs(rgb - ref)[mask]
    bright = ref[mask] > 1e-3
    return {
        "pixels": int(mask.sum()),
        "max_abs": float(err.max()),
        "max_rel": float((err[bright] / ref[mask][bright]).max()),
        "share": bounds.share(bound, ref, rgb, mask[..., None] & (ref > 1e-6)),
        "peak": float(ref[mask].max()),
    }


def metallic_instead_of_glossy(bpy, scene, f0s) -> None:
    """In the term-matched scene just rendered, replace each sphere's Glossy BSDF (colour 1) by Cycles'
    Metallic BSDF, F82 with a white edge tint, of base colour F0, the same distribution and roughness."""
    objects = sorted((o for o in scene.objects if o.type == "MESH"), key=lambda o: o.pass_index)
    for ob, f0 in zip(objects, f0s, strict=True):
        tree = ob.active_material.node_tree
        glossy = next(n for n in tree.nodes if n.bl_idname in {"ShaderNodeBsdfGlossy", "ShaderNodeBsdfAnisotropic"})
        assert tuple(glossy.inputs["Color"].default_value)[:3] == (1.0, 1.0, 1.0)
        metal = tree.nodes.new("ShaderNodeBsdfMetallic")
        metal.distribution, metal.fresnel_type = glossy.distribution, "F82"
        metal.inputs["Base Color"].default_value = (f0, f0, f0, 1.0)
        metal.inputs["Edge Tint"].default_value = (1.0, 1.0, 1.0, 1.0)
        metal.inputs["Roughness"].default_value = glossy.inputs["Roughness"].default_value
        for link in list(glossy.outputs[0].links):
            tree.links.new(metal.outputs[0], link.to_socket)
        tree.nodes.remove(glossy)


# -- one light group on constant inputs (tests/test_stress.py's probe), for the edge cases ------------

S = math.sqrt(0.5)
DIAGONAL = tuple(np.ones(3) / math.sqrt(3.0))
# (name, N, V, light position, n): docs/conventions.md's rows for the Phong family, N.L > 0 in each
EDGES = [
    ("N.H = 1 at the pole, n = 1e6", UP, UP, (0.0, 0.0, 2.0), 1.0e6),  # L = V = N: H = N exactly
    # L = V = N off the axes, where float32 may round N.H either side of 1 (the clamp's exact probe is
    # tests/test_stress.py::test_r_dot_v_rounded_above_1_is_clamped_to_1_exactly[blinn-phong], 4096 normals)
    ("L = V = N off the axes, n = 1e6", DIAGONAL, DIAGONAL, (2.0, 2.0, 2.0), 1.0e6),
    ("n = 0", UP, in_plane(-40.0), (1.0, 0.0, 1.0), 0.0),
    ("L = -V: H is zero, n = 5", UP, (-S, 0.0, -S), (1.0, 0.0, 1.0), 5.0),
    ("L = -V: H is zero, n = 0", UP, (-S, 0.0, -S), (1.0, 0.0, 1.0), 0.0),
    ("N.V < 0, lit", UP, tuple(np.array([-0.9, 0.0, -0.1]) / math.hypot(0.9, 0.1)), (1.0, 0.0, 1.0), 5.0),
    ("grazing light, N.L = 5e-4", UP, in_plane(-60.0), (2.0, 0.0, 1.0e-3), 5.0),
]
KS = (0.7, 0.8, 0.9)


def probe_against_numpy(bpy, specular: str, N, V, position, n: float) -> tuple[np.ndarray, np.ndarray]:
    """The specular term of one point light's group (Lambert + `specular`) rendered on constant inputs
    against the model's numpy on the same inputs; asserts the render finite and inside the derived bound
    (core/bounds.py light_bound), returns both (rendered, numpy)."""
    from test_stress import numpy_value, probe

    from illumination_lab.core import bounds
    from illumination_lab.core.scene import Light, Material, Options

    light, terms, Kd = Light(name="L", location=position), ("specular",), (0.0, 0.0, 0.0)
    got = probe(bpy, "point", ORIGIN, N, V, Kd, KS, n, light, terms=terms, specular=specular)
    want = numpy_value(ORIGIN, N, V, Kd, KS, n, light, terms=terms, specular=specular)
    m, options = Material(n=n, specular=specular), Options(diffuse=False, specular=True, attenuation=False)
    bound = bounds.light_bound(light, ORIGIN, N, V, {"diffuse": Kd, "specular": KS}, m, options)
    assert np.isfinite(got).all() and np.isfinite(want).all()
    assert ((got >= bound.lo) & (got <= bound.hi)).all(), (got[0, 0], want, bound)
    return got, want


# -- hypothesis strategies for random scenes -----------------------------------------------------------

unit = st.floats(0.0, 1.0)
colour = st.tuples(unit, unit, unit)


def material_strategy(n_max: float, checkers: tuple[float, ...]):
    """Random slide materials: every coefficient in [0, 1], n up to `n_max`, a checker frequency of `checkers`."""
    return st.builds(
        Material,
        ka=unit,
        kd=unit,
        ks=unit,
        n=st.floats(0.0, n_max),
        Od=colour,
        Os=colour,
        ki=unit,
        checker=st.sampled_from(checkers),
        Od2=colour,
    )


materials = material_strategy(60.0, (0.0, 0.0, 0.7))
lights = st.builds(
    Light,
    name=st.just("L"),
    type=st.sampled_from(["point", "spot", "directional"]),
    location=st.tuples(st.floats(-4, 4), st.floats(-6, -1), st.floats(-3, 4)),
    direction=st.tuples(st.floats(-1, 1), st.floats(0.2, 1), st.floats(-1, 0.3)),
    color=st.tuples(*[st.floats(0.0, 2.0)] * 3),
    c1=st.floats(0.0, 2.0),
    c2=st.floats(0.0, 1.0),
    c3=st.floats(0.0, 0.5),
    spot_angle=st.floats(0.05, 1.5),
    spot_exponent=st.floats(0.0, 20.0),
)
fogs = st.builds(
    lambda on, za, span, sa, sb, c: Fog(enabled=on, z_a=za, z_b=za + span, s_a=sa, s_b=sb, color=c),
    st.booleans(),
    st.floats(0.0, 12.0),
    st.floats(0.0, 10.0),
    unit,
    unit,
    colour,
)


def options_with(saturations=("clamp", "normalize", "none")):
    return st.builds(
        Options,
        **{t: st.booleans() for t in ("intrinsic", "ambient", "diffuse", "specular", "attenuation")},
        saturation=st.sampled_from(saturations),
    )


options = options_with(("clamp", "none"))  # what the passes can check: normalise divides by the image's maximum
coordinate = st.floats(-50.0, 50.0)
position = st.tuples(coordinate, coordinate, coordinate)


def rigid(angles, location) -> tuple[tuple[float, ...], ...]:
    """A camera's matrix_world: the XYZ Euler rotation `angles`, then the translation `location`."""
    (cx, cy, cz), (sx, sy, sz) = np.cos(angles), np.sin(angles)
    rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    m = np.eye(4)
    m[:3, :3], m[:3, 3] = rz @ ry @ rx, location
    return tuple(tuple(float(x) for x in row) for row in m)


angle = st.floats(-math.pi, math.pi)
cameras = st.builds(
    lambda kind, angles, location, fov_x, ortho_scale, resolution, clip_start: Camera(
        rigid(angles, location), kind, fov_x, ortho_scale, resolution, clip_start
    ),
    st.sampled_from(["PERSP", "ORTHO"]),
    st.tuples(angle, angle, angle),
    position,
    st.floats(1e-3, math.pi - 1e-3),  # the gate's range
    st.floats(1e-3, 1e3),
    st.tuples(st.integers(4, 64), st.integers(4, 64)),  # Blender's smallest resolution is 4; the gate allows 1
    st.floats(1e-6, 10.0),
)


@st.composite
def descriptions(draw):
    """Any scene the gate accepts and Blender can hold: cameras of both kinds anywhere, spheres, meshes
    of every shading and planes, every light type, fog, every switch and saturation mode."""
    objects, mats = [], {}
    for i in range(draw(st.integers(0, 3))):
        shape = draw(st.sampled_from(["sphere", "mesh", "plane"]))
        m = draw(materials)
        mats[f"m{i}"] = Material(
            **{
                **m.__dict__,
                "n": draw(st.floats(0.0, 1e6)),
                "kr": draw(unit),
                "kt": draw(unit),
                "ior": draw(st.floats(1.0, 3.0)),
                "shading": draw(st.sampled_from(["per-pixel", "gouraud", "flat"])) if shape == "mesh" else "per-pixel",
            }
        )
        objects.append(
            Object(
                name=f"S{i}",
                material=f"m{i}",
                shape=shape,
                center=draw(position),
                radius=draw(st.floats(1e-4, 1e4)),
                segments=draw(st.integers(3, 16)),
                rings=draw(st.integers(2, 8)),
                size=draw(st.floats(1e-4, 1e5)),
            )
        )
    lit = draw(st.lists(lights, max_size=3))
    lit = [
        Light(
            **{
                **li.__dict__,
                "name": f"L{i}",
                "location": draw(position),
                "direction": draw(position.filter(lambda v: math.hypot(*v) > 1e-3)),
                "color": draw(st.tuples(*[st.floats(0.0, 1e4)] * 3)),
                # Blender's smallest spot is 1 degree (its spot_size), gamma 0.5 degrees; the gate allows 0.
                "spot_angle": draw(st.floats(0.01, math.pi / 2)),
            }
        )
        for i, li in enumerate(lit)
    ]
    return Scene(
        camera=draw(cameras),
        objects=objects,
        materials=mats,
        lights=lit,
        ambient=draw(st.tuples(*[st.floats(0.0, 1e4)] * 3)),
        fog=draw(fogs),
        options=draw(options_with()),
    )
