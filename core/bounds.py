"""How far the node path's float32 image may lie from the float64 reference on the same points: the
bound every nodes-against-numpy test asserts, derived, not measured (docs/conventions.md, Float precision).

`passes_bound(desc, P, N, index)` evaluates the reference's own formulas (core/illumination.py and each
material's reflection models) on intervals (core/interval.py), pixel by pixel:
- Blender's Position and Normal passes are the shader's own inputs: they enter exactly (the shader
  does not renormalise N, and the interval of the reference's normalisation covers that);
- every scene parameter enters as the node path reads it: float32 storage (U) and, on the live path,
  a light's I_L rebuilt as power x (colour / power) (2 U more): INPUT relative; a light's direction
  through Blender's Euler rotation and the Vector Rotate node: DIRECTION (tests/test_bounds.py checks
  both on Blender's own values);
- the view vector is Cycles' camera ray, the reference's the line from the camera to the pass point;
  the view depth is Cycles' world-to-camera transform: VIEW and DEPTH (derived below);
- every operation widens by interval.ROUNDING; a comparison near its threshold takes both branches.
Polygon meshes (S13-S15) add the vertex data the geometry nodes compute (MESH_POINT, MESH_NORMAL) and
the barycentric weights Cycles interpolates with (`weight_error`).
"""

from __future__ import annotations

import copy

import numpy as np

from . import illumination, proxy, reference
from .camera import frame
from .interval import TINY, Interval, U, hull
from .scene import Fog, Light, Material, Scene
from .vectors import normalize

INPUT = 4.0 * U  # relative, every parameter (see the module docstring)
DIRECTION = 64.0 * U  # absolute per component of a light's unit direction
# A driver writes a value in (0, 1e-4] as 0; the live groups' drivers carry values times 2^20
# (nodes/drivers.py), so a parameter of magnitude up to this may reach them as 0.
DRIVER_FLOOR = 1.0e-4 / 2.0**20
# The pass point is Cycles' hit interpolated from the triangle's corners: within 4 U (|P| + |corner|)
# of the camera ray, 8 U |P| at most for corners no farther out than P is; Cycles' own camera ray
# direction adds the rounding of its raster-to-world transform and normalisation, 8 U.
VIEW = (8.0 * U, 8.0 * U)  # (relative to |P| / distance, absolute) on each component of V
DEPTH = 8.0 * U  # relative to |P| + |camera|: View Z Depth through Cycles' float32 world-to-camera matrix
MESH_POINT = 4.0 * U  # relative to |vertex| + |object centre|: float32 vertices moved to world space
MESH_NORMAL = 32.0 * U  # absolute per component: the geometry nodes' face and S14 vertex normals
WEIGHT = 16.0 * U  # times (|P| + |corner|) / (altitude x cos of incidence): a barycentric weight
# Cycles' term-matched path where the counterparts are exact (docs/conventions.md, "Exact counterparts"):
PASS_NORMAL = 16.0 * U  # absolute per component: with a BSDF, the Normal pass is the closure's N renormalised
LIGHT_PATH = 64.0 * U  # relative: the 16 float32 operations of a point light's sample, node tree, pdf and film


def _number(x):
    """A parameter as the node path may read it: INPUT relative, and 0 for a value a driver flushes."""
    x = np.asarray(x, float)
    read = Interval.around(x, relative=INPUT)
    flushed = np.abs(x) <= DRIVER_FLOOR
    return Interval(
        np.where(flushed, np.minimum(read.lo, 0.0), read.lo), np.where(flushed, np.maximum(read.hi, 0.0), read.hi)
    )


def as_read(desc: Scene) -> Scene:
    """`desc` with every parameter the local model reads as the interval the node path may read."""
    out = copy.copy(desc)
    out.materials = {}
    for key, m in desc.materials.items():
        w = copy.copy(m)
        for name in ("ka", "kd", "ks", "Od", "Os", "ki", "checker", "Od2"):
            setattr(w, name, _number(getattr(m, name)))
        w.params = {k: _number(v) for k, v in m.params.items()}
        out.materials[key] = w
    out.lights = [
        Light(
            name=li.name,
            type=li.type,
            location=_number(li.location),
            direction=Interval.around(normalize(np.asarray(li.direction, float)), absolute=DIRECTION),
            color=_number(li.color),
            c1=_number(li.c1),
            c2=_number(li.c2),
            c3=_number(li.c3),
            spot_angle=_number(li.spot_angle),
            spot_exponent=_number(li.spot_exponent),
        )
        for li in desc.lights
    ]
    out.ambient = _number(desc.ambient)
    f = desc.fog
    out.fog = Fog(f.enabled, *(_number(v) for v in (f.z_a, f.z_b, f.s_a, f.s_b, f.color)))
    return out


def view(desc: Scene, P: np.ndarray) -> tuple[Interval, Interval]:
    """V and the view depth Z at pass points P, as the node path may compute them."""
    loc, _, forward = frame(desc.camera)
    size = np.linalg.norm(P, axis=-1, keepdims=True) + np.linalg.norm(loc)
    if desc.camera.type == "ORTHO":
        V = Interval.around(np.broadcast_to(-forward, P.shape), absolute=VIEW[1])
    else:
        eye = Interval.around(loc, relative=INPUT)
        distance = np.maximum(np.linalg.norm(P - loc, axis=-1, keepdims=True), 1e-12)
        V = normalize(eye - Interval(P))
        slack = VIEW[0] * size / distance + VIEW[1]
        V = Interval(V.lo - slack, V.hi + slack)
    Z = illumination.dot(Interval(P) - Interval.around(loc, relative=INPUT), Interval.around(forward, relative=INPUT))
    return V, Interval(Z.lo - DEPTH * size, Z.hi + DEPTH * size)


def passes_bound(desc: Scene, P: np.ndarray, N: np.ndarray, index: np.ndarray, normal: float = 0.0) -> Interval:
    """The interval each pixel's RGB may take in the node path, given Blender's passes (H, W, 3) and the
    object index (-1: background, which is 0); rows as the passes. `normal` widens each component of the
    Normal pass (absolute) where it is not exactly the shader's N."""
    read = as_read(desc)
    V, Z = view(desc, P)
    lo, hi = np.zeros((*index.shape, 3)), np.zeros((*index.shape, 3))
    for k, ob in enumerate(desc.objects):
        mask = index == k
        if not mask.any():
            continue
        m = read.materials[ob.material]
        if ob.shape == "mesh":
            I = _mesh_intensity(desc, read, ob, P[mask], V[mask])
        else:
            args = (m, read.lights, read.ambient, desc.options)
            normals = Interval.around(N[mask], absolute=normal)
            I = illumination.intensity(Interval(P[mask]), normals, V[mask], *args)
        I = Interval.of(illumination.fog_and_saturate(I, Z[mask], read.fog, desc.options))  # exact where no term is on
        lo[mask], hi[mask] = I.lo, I.hi
    if desc.options.saturation == "normalize":
        covered = index >= 0
        peak = Interval(lo[covered].max(), hi[covered].max()) if covered.any() else Interval(1.0)
        scaled = Interval(lo, hi) / peak
        lo, hi = np.where(covered[..., None], scaled.lo, 0.0), np.where(covered[..., None], scaled.hi, 0.0)
    return Interval(lo, hi)


def cycles_bound(desc: Scene, P: np.ndarray, N: np.ndarray, index: np.ndarray) -> Interval:
    """The interval each pixel of Cycles' term-matched render (renderers/cycles.py `matched`) may take
    where every lit term's counterpart is exact: the closure evaluates the model's own formula in float32,
    so the node path's bound holds for it once the Normal pass is widened by PASS_NORMAL; the light's
    own float32 path adds LIGHT_PATH relative. Derived for one point light without attenuation: with more,
    each sample lights the point by one light picked at random, weighted by its odds (noise, not float32)."""
    if len(desc.lights) > 1 or any(light.type != "point" for light in desc.lights) or desc.options.attenuation:
        raise ValueError("cycles_bound is derived for point lights without attenuation, one in the scene")
    b = passes_bound(desc, P, N, index, normal=PASS_NORMAL)
    slack = LIGHT_PATH * np.maximum(np.abs(b.lo), np.abs(b.hi))
    return Interval(b.lo - slack, b.hi + slack)


def exact_spheres_bound(desc: Scene) -> tuple[Interval, np.ndarray, np.ndarray]:
    """The interval each pixel's RGB may take where analytic mode shows an exact sphere, from the
    description alone (no passes): the shader's intersection (core/proxy.intersect, operation for
    operation) on intervals, then the local model, fog and saturation. Returns the bound, the pixels it
    bounds (where the reference shows an exact sphere) and the pixels where float32 may decide coverage
    either way (an exact sphere's hit is "maybe": a ray grazing it, or meeting it at the clip start).

    Inputs as the node path reads them: the pixel pitch, centre, radius and clip start at INPUT; the
    centre in camera space also through Cycles' float32 world-to-camera transform (DEPTH of |C| +
    |camera|, as the live groups compute it; a constant graph's is closer); the camera-to-world rotation
    of the result at INPUT per entry. The sample is snapped to its pixel centre exactly (nodes/sphere.py).
    """
    read = as_read(desc)
    cam = desc.camera
    x, y, pitch = proxy.pixel_centres(cam)
    step = Interval.around(pitch, relative=INPUT)
    a, b = x * step, y * step
    ortho = cam.type == "ORTHO"
    near = 0.0 if ortho else Interval.around(cam.clip_start, relative=INPUT)
    rows = Interval.around(proxy.camera_to_world(cam), absolute=INPUT)
    eye = np.linalg.norm(frame(cam)[0])
    index = reference.geometry(desc)["index"]
    exact = proxy.exact_materials(desc)
    lo, hi = np.full((*index.shape, 3), np.nan), np.full((*index.shape, 3), np.nan)
    bounded, uncertain = np.zeros(index.shape, bool), np.zeros(index.shape, bool)
    for k, ob in enumerate(desc.objects):
        if ob.material not in exact:
            continue
        centre = proxy.camera_point(cam, ob.center)
        slack = DEPTH * (np.linalg.norm(ob.center) + eye)
        hit = proxy.intersect(
            a,
            b,
            Interval.around(centre, relative=INPUT, absolute=slack),
            Interval.around(ob.radius, relative=INPUT),
            ortho,
            near,
        )
        uncertain |= hit["hit"].lo[..., 0] != hit["hit"].hi[..., 0]
        mask = index == k
        if not mask.any():
            continue
        offset, d = hit["offset"][mask], hit["d"][mask]
        world = np.concatenate([np.sum(rows[i] * offset, axis=-1, keepdims=True) for i in range(3)], axis=-1)
        P = Interval.around(np.asarray(ob.center, float), relative=INPUT) + world
        N = world * (hit["sigma"][mask] / Interval.around(ob.radius, relative=INPUT))
        V = -np.concatenate([np.sum(rows[i] * d, axis=-1, keepdims=True) for i in range(3)], axis=-1)
        m = read.materials[ob.material]
        I = illumination.intensity(P, N, V, m, read.lights, read.ambient, desc.options)
        I = Interval.of(illumination.fog_and_saturate(I, hit["Z"][mask], read.fog, desc.options))
        lo[mask], hi[mask], bounded[mask] = I.lo, I.hi, True
    if desc.options.saturation == "normalize":
        if (bounded != (index >= 0)).any():
            raise ValueError("normalisation divides by the image's maximum: every covered pixel needs a bound")
        peak = Interval(lo[bounded].max(), hi[bounded].max()) if bounded.any() else Interval(1.0)
        scaled = Interval(lo, hi) / peak
        lo, hi = scaled.lo, scaled.hi
    return Interval(lo, hi), bounded, uncertain


def weight_error(desc: Scene, poly, tri: np.ndarray, P: np.ndarray) -> np.ndarray:
    """How far Cycles' barycentric weights of a hit may lie from the reference's, per point: the pass
    point is off the triangle's plane by its rounding (4 U of |P| + |corner|), which the reference's ray
    through it turns into an in-plane shift of that over the cosine of incidence; a weight moves by the
    shift over the triangle's altitude. WEIGHT allows twice that, and Cycles' own intersection as much."""
    tris, _ = poly.triangles
    a, b, c = (poly.verts[tris[tri, j]] for j in range(3))
    normal = np.cross(b - a, c - a)
    area2 = np.linalg.norm(normal, axis=-1)
    longest = np.max([np.linalg.norm(x - y, axis=-1) for x, y in ((a, b), (b, c), (c, a))], axis=0)
    altitude = area2 / longest
    loc, _, _ = frame(desc.camera)
    ray = P - loc
    cos = np.abs(np.sum(normal * ray, axis=-1)) / (area2 * np.linalg.norm(ray, axis=-1))
    corner = np.max([np.linalg.norm(x, axis=-1) for x in (a, b, c)], axis=0)
    return WEIGHT * (np.linalg.norm(P, axis=-1) + corner) / (altitude * np.maximum(cos, 1e-6))


def _vertex_data(desc: Scene, ob, points: np.ndarray, normals: np.ndarray):
    """Points and normals as the geometry nodes compute them in world space (float32)."""
    size = np.linalg.norm(points, axis=-1, keepdims=True) + np.linalg.norm(ob.center)
    return Interval.around(points, absolute=MESH_POINT * size), Interval.around(normals, absolute=MESH_NORMAL)


def mesh_values(desc: Scene, ob, read: Scene | None = None) -> dict[str, Interval]:
    """The model at a polygon mesh's vertices (S14's normals, Gouraud: "il_gouraud") and face centres
    (the face normals, flat: "il_flat") as IL Mesh Shading's geometry nodes compute them in float32."""
    read = read or as_read(desc)
    poly = reference.polygon_mesh(ob)
    args = (read.materials[ob.material], read.lights, read.ambient, desc.options)
    eye = Interval.around(frame(desc.camera)[0], relative=INPUT)
    out = {}
    for attr, at, normal in (
        ("il_gouraud", poly.verts, poly.vertex_normals),
        ("il_flat", poly.face_centres, poly.face_normals),
    ):
        points, normals = _vertex_data(desc, ob, at, normal)
        out[attr] = Interval.of(illumination.intensity(points, normals, normalize(eye - points), *args))
    return out


def _mesh_intensity(desc: Scene, read: Scene, ob, P: np.ndarray, V: Interval) -> Interval:
    """I at points P on a polygon mesh per its shading (S13-S15), as the geometry nodes and Cycles'
    interpolation compute it: the vertex or face values as intervals, the weights within weight_error."""
    poly = reference.polygon_mesh(ob)
    m = read.materials[ob.material]
    tri, uv = reference.locate(desc, poly, P)
    tris, owner = poly.triangles
    w = np.stack([1.0 - uv[:, 0] - uv[:, 1], uv[:, 0], uv[:, 1]], axis=-1)
    dw = weight_error(desc, poly, tri, P)[:, None]
    weights = Interval(np.clip(w - dw, 0.0, 1.0), np.clip(w + dw, 0.0, 1.0))[..., None]
    corners = tris[tri]
    if m.shading == "flat":
        return _face_values(poly, mesh_values(desc, ob, read)["il_flat"], tri, owner, w, dw)
    if m.shading == "gouraud":
        return np.sum(weights * mesh_values(desc, ob, read)["il_gouraud"][corners], axis=1)
    _, normals = _vertex_data(desc, ob, poly.verts, poly.vertex_normals)
    N = np.sum(weights * normals[corners], axis=1)  # S15: S14 normals interpolated, then renormalised
    return illumination.intensity(Interval(P), normalize(N), V, m, read.lights, read.ambient, desc.options)


def _face_values(poly, faces: Interval, tri, owner, w, dw) -> Interval:
    """Flat shading: the face's value; near a polygon edge (a weight within its error of 0), Cycles may
    have hit the polygon across it, so the hull of both."""
    face = owner[tri]
    out = faces[face]
    neighbour = _neighbours(poly)
    tris, _ = poly.triangles
    for j in range(3):  # the edge opposite corner j of the triangle
        near = w[:, j] <= dw[:, 0]
        if not near.any():
            continue
        a, b = tris[tri[near], (j + 1) % 3], tris[tri[near], (j + 2) % 3]
        other = faces[np.array([_across(neighbour, x, y, f) for x, y, f in zip(a, b, face[near], strict=True)])]
        both = hull(out[near], other)
        lo, hi = out.lo.copy(), out.hi.copy()
        lo[near], hi[near] = both.lo, both.hi
        out = Interval(lo, hi)
    return out


def _across(neighbour: dict, x: int, y: int, face: int) -> int:
    """The polygon on the other side of edge (x, y) from `face` (itself for an edge inside it)."""
    others = neighbour.get((min(x, y), max(x, y)), {face}) - {face}
    return min(others) if others else face


def _neighbours(poly) -> dict[tuple[int, int], set[int]]:
    """The polygons on each edge (vertex pair), from the mesh's loops."""
    out: dict[tuple[int, int], set[int]] = {}
    for face, (start, size) in enumerate(zip(poly.starts, poly.sizes, strict=True)):
        ring = poly.loops[start : start + size]
        for x, y in zip(ring, np.roll(ring, -1), strict=True):
            out.setdefault((min(x, y), max(x, y)), set()).add(face)
    return out


def contains(bound: Interval, rgb: np.ndarray, mask: np.ndarray) -> bool:
    """Whether every covered pixel's value lies in its interval."""
    return bool(((rgb >= bound.lo) & (rgb <= bound.hi))[mask].all())


def share(bound: Interval, reference_rgb: np.ndarray, rgb: np.ndarray, mask: np.ndarray) -> float:
    """The largest error over its side of the bound: |value - reference| / (its bound's distance from the
    reference), over covered pixels and channels; below 1 inside the bound (0 where they are equal)."""
    err = rgb - reference_rgb
    room = np.where(err > 0, bound.hi - reference_rgb, reference_rgb - bound.lo)
    with np.errstate(divide="ignore", invalid="ignore"):  # below TINY: a float32 denormal flushed to zero
        ratio = np.where(np.abs(err) <= TINY, 0.0, np.abs(err) / room)
    return float(np.nan_to_num(ratio, nan=np.inf)[mask].max()) if mask.any() else 0.0


def light_bound(light: Light, P, N, V, colours: dict, m: Material, options) -> Interval:
    """The interval one light group's output may take for constant inputs (a probe): every input as a
    float32 socket value (INPUT), every operation rounded."""
    read = as_read(Scene(camera=None, materials={"m": m}, lights=[light]))
    args = [Interval.around(np.asarray([x], float), relative=INPUT) for x in (P, N, V)]
    tints = {t: Interval.around(np.asarray(c, float), relative=INPUT) for t, c in colours.items()}
    return illumination.light_contribution(read.lights[0], *args, read.materials["m"], tints, options)[0]
