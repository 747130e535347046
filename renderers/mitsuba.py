"""Mitsuba 3 beside Cycles (issue 25, docs/mitsuba.md): the scene description as a Mitsuba scene (analytic
spheres, rectangles for planes, polygon meshes of core/polymesh.py's triangles, the camera, the lights), each
term its model's Mitsuba BSDF (core/reflection: Lambert is Mitsuba's `diffuse`, Phong a BSDF in Python).

`mitsuba-direct` is the counterpart of `cycles-matched`: the local terms, direct light only, no shadows.
Mitsuba's own camera makes one ray per pixel through its exact centre (sensor.sample_ray at the centre's
film position: no sampler, no noise); Mitsuba intersects it; for each light, Mitsuba's emitter gives the
direction and the radiance, and each term's BSDF its f cos, so a pixel is the sum over the lights of
I_L pi f cos (docs/conventions.md) with no shadow ray. The emitters hold pi I_L; a point or spot light's
1 / d^2 is undone by d^2 (Mitsuba's lights fall off, the slides' do not), and f_at (S7) and Warn's
(-L.D)^p (S12) are applied on top, as Cycles' light node trees apply them. The ambient term and k_i
are the local term of the camera ray's pixel; fog (S8) and saturation (S11) the post step of every path.
A polygon mesh is shaded as core/reference.py shades it: per pixel (S15) at the hit, its shading normal
Mitsuba's interpolation of the S14 vertex normals; flat (S13) by the same lights and BSDFs at the centre of
the hit triangle's polygon, with its normal. Gouraud (S14) is refused (registry.mitsuba_direct_limits).

The optional extra (`make mitsuba`): without it the registry refuses before any work (registry.py,
`mitsuba_limits`).
"""

from __future__ import annotations

import glob
import math
import os
import time

import numpy as np

from ..core import illumination, reflection, vectors
from ..core.camera import frame, view_vectors
from ..core.polymesh import PolyMesh
from ..core.reference import polygon_mesh
from ..core.scene import Scene
from .registry import mitsuba_direct_limits, refuse
from .result import Result

LLVM = "llvm_ad_rgb"  # the vectorised variant: needs LLVM >= 19 (Debian 12's LLVM 15 aborts in it)
SCALAR = "scalar_rgb"  # one ray at a time, where LLVM 19 is not there
LIBLLVM = ("/usr/lib/llvm-19/lib/libLLVM.so.19.1", "/usr/lib/*/libLLVM.so.19.1")  # Debian's libllvm19


def libllvm() -> str | None:
    """The libLLVM 19 Dr.Jit is to load: DRJIT_LIBLLVM_PATH if set, else Debian's libllvm19, else None."""
    given = os.environ.get("DRJIT_LIBLLVM_PATH")
    if given:
        return given
    found = [p for pattern in LIBLLVM for p in sorted(glob.glob(pattern))]
    return found[0] if found else None


def load(variant: str | None = None):
    """mitsuba, its variant set: `variant`, else LLVM where libLLVM 19 is there, else the scalar one."""
    path = libllvm()
    if path:  # read once, when Dr.Jit first starts its LLVM backend
        os.environ.setdefault("DRJIT_LIBLLVM_PATH", path)
    import mitsuba as mi

    mi.set_variant(variant or (LLVM if path else SCALAR))
    return mi


def rgb(values) -> dict:
    """A constant colour as a Mitsuba texture."""
    return {"type": "rgb", "value": [float(v) for v in values]}


def object_colour(mi, ob, m, scale) -> dict:
    """`scale` x O_d as a Mitsuba texture (`scale` per channel: k_d for the diffuse term, k_a I_a for the
    ambient): the checker of a plane (O_d, O_d2 on the odd squares of side `checker` in world X, Y) is
    Mitsuba's checkerboard on the rectangle's uv, (u, v) = ((x, y) / half + 1) / 2, mapped to (X, Y) /
    (2 checker): colour0 where both halves agree, on the even squares."""
    colour = rgb(np.multiply(scale, m.Od))
    if m.checker <= 0:
        return colour
    half, scale_uv = ob.size / 2.0, ob.size / (2.0 * m.checker)
    offset = [(ob.center[a] - half) / (2.0 * m.checker) for a in (0, 1)]
    to_uv = mi.ScalarTransform3f().translate(offset) @ mi.ScalarTransform3f().scale([scale_uv, scale_uv])
    return {"type": "checkerboard", "color0": colour, "color1": rgb(np.multiply(scale, m.Od2)), "to_uv": to_uv}


def terms(mi, desc: Scene, ob) -> list:
    """(model, Mitsuba BSDF) of each term of `ob`'s material that is on: its model's `mitsuba`, of colour
    k_d O_d (the checker's texture) or k_s O_s."""
    m = desc.materials[ob.material]
    colours = {"diffuse": object_colour(mi, ob, m, (m.kd,) * 3), "specular": rgb(m.ks * c for c in m.Os)}
    models = [(reflection.MODELS[getattr(m, t)], colours[t]) for t in reflection.TERMS if getattr(desc.options, t)]
    return [(model, mi.load_dict(model.mitsuba(m.params, colour))) for model, colour in models]


def sensor(mi, desc: Scene) -> dict:
    """The camera: Blender's (looking along local -Z, y up, the fov or ortho scale across the width)."""
    cam = desc.camera
    loc, rot, forward = frame(cam)
    place = mi.ScalarTransform4f().look_at(origin=list(loc), target=list(loc + forward), up=list(rot[:, 1]))
    w, h = cam.resolution
    film = {"type": "hdrfilm", "width": w, "height": h}
    if cam.type == "ORTHO":  # Mitsuba's orthographic film spans [-1, 1] of its local x: scaled to the width
        half = cam.ortho_scale / 2.0
        return {
            "type": "orthographic",
            "to_world": place @ mi.ScalarTransform4f().scale([half, half, 1.0]),
            "film": film,
        }
    fov = math.degrees(cam.fov_x)
    return {
        "type": "perspective",
        "to_world": place,
        "fov": fov,
        "fov_axis": "x",
        "near_clip": cam.clip_start,
        "film": film,
    }


def corner_angle_normals(poly: PolyMesh) -> np.ndarray:
    """Blender's smooth vertex normals, which Cycles interpolates on the shade_smooth meshes of
    addon/blender_mesh.py: the adjacent polygons' normals weighted by each polygon's angle at the vertex,
    normalised (bpy 5.0's mesh.vertex_normals within 4e-6), where S14 (PolyMesh.vertex_normals) weighs them
    equally."""
    base, size = np.repeat(poly.starts, poly.sizes), np.repeat(poly.sizes, poly.sizes)
    corner = np.arange(len(poly.loops)) - base
    here = poly.verts[poly.loops]
    sides = [vectors.normalize(poly.verts[poly.loops[base + (corner + s) % size]] - here) for s in (-1, 1)]
    angle = np.arccos(np.clip(np.sum(sides[0] * sides[1], axis=-1), -1.0, 1.0))
    total = np.zeros_like(poly.verts)
    np.add.at(total, poly.loops, angle[:, None] * np.repeat(poly.face_normals, poly.sizes, axis=0))
    return vectors.normalize(total)


def mesh(mi, name: str, poly: PolyMesh, normals: np.ndarray) -> object:
    """`poly` as a Mitsuba mesh: its fan triangles (PolyMesh.triangles, the reference's and Blender's), corners
    in their order, so that Mitsuba's barycentrics (prim_uv) weigh corners 1 and 2 as the reference's do,
    and per-vertex `normals`, which Mitsuba interpolates and renormalises into the shading normal."""
    tris, _ = poly.triangles
    shape = mi.Mesh(name, len(poly.verts), len(tris), has_vertex_normals=True)
    params = mi.traverse(shape)
    params["vertex_positions"] = np.ravel(poly.verts).astype(np.float32)
    params["faces"] = np.ravel(tris).astype(np.uint32)
    params["vertex_normals"] = np.ravel(normals).astype(np.float32)
    params.update()
    return shape


def scene_dict(mi, desc: Scene, normals=lambda poly: poly.vertex_normals) -> dict:
    """The Mitsuba scene: shapes `object{k}`, lights `light{k}` (pi I_L), the sensor; a polygon mesh's vertex
    `normals(poly)`: S14's (`mitsuba-direct`, the reference's) or Blender's (`mitsuba`, Cycles')."""
    d = {"type": "scene", "sensor": sensor(mi, desc)}
    for k, ob in enumerate(desc.objects):
        if ob.shape == "sphere":
            d[f"object{k}"] = {"type": "sphere", "center": list(ob.center), "radius": ob.radius}
        elif ob.shape == "mesh":
            poly = polygon_mesh(ob)
            d[f"object{k}"] = mesh(mi, f"object{k}", poly, normals(poly))
        else:  # Mitsuba's rectangle is [-1, 1]^2 in z = 0, normal +z: the square of side `size` at `center`
            half = ob.size / 2.0
            to_world = mi.ScalarTransform4f().translate(list(ob.center)) @ mi.ScalarTransform4f().scale([half, half, 1])
            d[f"object{k}"] = {"type": "rectangle", "to_world": to_world}
    for k, light in enumerate(desc.lights):
        value = {"type": "rgb", "value": [math.pi * c for c in light.color]}
        if light.type == "directional":
            d[f"light{k}"] = {"type": "directional", "direction": list(light.direction), "irradiance": value}
        elif light.type == "point":
            d[f"light{k}"] = {"type": "point", "position": list(light.location), "intensity": value}
        else:  # Warn's hard cut-off at gamma: no transition band (beam width = cut-off)
            axis = np.asarray(light.direction, float)
            up = np.cross(axis, (1.0, 0.0, 0.0) if abs(axis[0]) < 0.9 * np.linalg.norm(axis) else (0.0, 1.0, 0.0))
            place = mi.ScalarTransform4f().look_at(
                origin=list(light.location), target=list(np.asarray(light.location) + axis), up=list(up)
            )
            angle = math.degrees(light.spot_angle)
            d[f"light{k}"] = {"type": "spot", "to_world": place, "cutoff_angle": angle, "beam_width": angle}
            d[f"light{k}"]["intensity"] = value
    return d


def light_radiance(mi, desc: Scene, k: int, emitter, si, active):
    """(Mitsuba's direction sample from `si` to light k, its radiance as the slides' light: pi I_L, no
    1 / d^2 (undone by d^2), x f_at (S7) where attenuation is on, x Warn's (-L.D)^p for a spot)."""
    import drjit as dr

    light = desc.lights[k]
    ds, radiance = emitter.sample_direction(si, mi.Point2f(0.5), active)
    if light.type != "directional":  # the slides' point and spot lights do not fall off
        radiance *= dr.square(ds.dist)
        if desc.options.attenuation:
            d = ds.dist
            radiance /= dr.maximum(light.c1 + light.c2 * d + light.c3 * d * d, 1.0)
    if light.type == "spot" and light.spot_exponent != 0.0:
        axis = mi.Vector3f(np.asarray(light.direction, float) / np.linalg.norm(light.direction))
        radiance *= dr.power(dr.maximum(dr.dot(-ds.d, axis), 0.0), light.spot_exponent)
    return ds, radiance


def local(mi, desc: Scene, scene, bsdfs: list, si, active) -> object:
    """sum over lights and `bsdfs` of I_L pi f cos (x f_at, x (-L.D)^p) at the interactions `si`, no shadows."""
    import drjit as dr

    emitters = {e.id(): e for e in scene.emitters()}
    total, ctx = mi.Color3f(0.0), mi.BSDFContext()
    for k in range(len(desc.lights)):
        ds, radiance = light_radiance(mi, desc, k, emitters[f"light{k}"], si, active)
        wo = si.to_local(ds.d)
        for bsdf in bsdfs:
            total += dr.select(active, bsdf.eval(ctx, si, wo, active) * radiance, 0.0)
    return total


def lit(mi, desc: Scene, scene, si, lobes: list) -> object:
    """`local` on each object where the camera rays of `si` hit it. `lobes`: per object, the Mitsuba BSDFs of
    its terms that are on."""
    import drjit as dr

    total = mi.Color3f(0.0)
    shapes = {s.id(): s for s in scene.shapes()}
    for j, bsdfs in enumerate(lobes):
        on = _on(mi, si, shapes[f"object{j}"])
        total += dr.select(on, local(mi, desc, scene, bsdfs, si, on), 0.0)
    return total


def at_points(mi, desc: Scene, scene, bsdfs: list, P, N) -> np.ndarray:
    """`local` (n, 3) at points P with normals N (numpy, (n, 3)) facing the camera, seen from it."""
    import drjit as dr

    V = view_vectors(desc.camera, P)[0]
    scalar = mi.variant() == SCALAR
    rows = zip(P, N, V, strict=True) if scalar else [(P.T, N.T, V.T)]
    found = []
    for p, n, v in rows:
        si = dr.zeros(mi.SurfaceInteraction3f, *(() if scalar else (len(P),)))
        si.t, si.p, si.n = 0.0, mi.Point3f(*p), mi.Normal3f(*n)
        si.sh_frame = mi.Frame3f(si.n)
        si.wi = si.to_local(mi.Vector3f(*v))
        found.append(np.asarray(local(mi, desc, scene, bsdfs, si, si.is_valid()), float))
    return np.array(found).reshape(-1, 3) if scalar else found[0].T


def flat(mi, desc: Scene, scene, lobes: list, index, prim, colour) -> None:
    """Into `colour` (pixels, 3), each flat mesh's pixels (object `index`, Mitsuba's triangle `prim`): `local`
    at their polygon's centre with its normal (S13), as core/reference.py shades them."""
    for k, ob in enumerate(desc.objects):
        on = index == k
        if ob.shape == "mesh" and desc.materials[ob.material].shading == "flat" and on.any():
            poly = polygon_mesh(ob)
            face = at_points(mi, desc, scene, lobes[k], poly.face_centres, poly.face_normals)
            colour[on] = face[poly.triangles[1][prim[on]]]


def render_direct(desc: Scene, variant: str | None = None) -> Result:
    """`mitsuba-direct`: the local terms, one ray through each pixel's centre, no shadows (module doc).
    `variant`: Mitsuba's (default: LLVM where it can run, else scalar)."""
    refuse(mitsuba_direct_limits(desc))
    start = time.perf_counter()
    mi = load(variant)
    scene = mi.load_dict(scene_dict(mi, desc))
    lobes = [[bsdf for _, bsdf in terms(mi, desc, ob)] for ob in desc.objects]
    built = time.perf_counter() - start
    start = time.perf_counter()
    w, h = desc.camera.resolution
    i, j = np.meshgrid((np.arange(w) + 0.5) / w, (np.arange(h) + 0.5) / h)
    cam = scene.sensors()[0]
    if mi.variant() == SCALAR:  # one pixel a call
        shaded = [
            _pixel(mi, desc, scene, cam, lobes, mi.ScalarPoint2f(x, y))
            for x, y in zip(i.ravel(), j.ravel(), strict=True)
        ]
        colour, P, index, prim = (np.array([s[n] for s in shaded], float) for n in range(4))
    else:
        colour, P, index, prim = _pixel(mi, desc, scene, cam, lobes, mi.Point2f(i.ravel(), j.ravel()))
        colour, P = np.asarray(colour, float).T, np.asarray(P, float).T
    colour = np.array(np.broadcast_to(colour, (w * h, 3)))  # one value where no light lit anything
    flat(mi, desc, scene, lobes, np.asarray(index, int), np.asarray(prim, int), colour)
    index = np.asarray(index, int).reshape(h, w)
    rgba = np.zeros((h, w, 4), np.float32)
    covered = index >= 0
    I = colour.reshape(h, w, 3)[covered]
    for k, ob in enumerate(desc.objects):  # the local term of the camera ray's pixel (S2, S3)
        m, mask = desc.materials[ob.material], index[covered] == k
        if desc.options.ambient:
            I[mask] += m.ka * np.multiply(
                desc.ambient, illumination.object_colour(P.reshape(h, w, 3)[covered][mask], m)
            )
        if desc.options.intrinsic:
            I[mask] += m.ki
    loc, _, forward = frame(desc.camera)
    Z = ((P.reshape(h, w, 3)[covered] - loc) @ forward)[:, None]
    rgba[covered, :3] = illumination.fog_and_saturate(I, Z, desc.fog, desc.options)
    rgba[covered, 3] = 1.0
    if desc.options.saturation == "normalize":
        rgba = illumination.normalize_image(rgba)
    settings = {"engine": "Mitsuba 3", "mitsuba": mi.__version__, "variant": mi.variant(), "spp": 1}
    settings |= {"pixel_sampling": "the pixel centre, one ray", "shadows": False, "ambient": "local"}
    return Result(rgba, desc, {"build": built, "render": time.perf_counter() - start}, settings, {"index": index})


def _pixel(mi, desc: Scene, scene, cam, lobes, position):
    """(lit colour, hit point, object index or -1, triangle index) of the rays through film `position`s
    (vectorised or one)."""
    import drjit as dr

    ray, _ = cam.sample_ray(0.0, 0.5, position, mi.Point2f(0.5))
    hit = scene.ray_intersect_preliminary(ray)
    si = hit.compute_surface_interaction(ray)
    index = dr.full(mi.Int32, -1, dr.width(si.t)) if mi.variant() != SCALAR else -1
    for shape in scene.shapes():
        index = dr.select(_on(mi, si, shape), int(shape.id()[len("object") :]), index)
    return lit(mi, desc, scene, si, lobes), si.p, index, hit.prim_index


def _on(mi, si, shape):
    """Where the rays of `si` hit `shape` (a pointer array's lanes, or one ray's answer in the scalar variant)."""
    return si.is_valid() & (si.shape == (shape if mi.variant() == SCALAR else mi.ShapePtr(shape)))
