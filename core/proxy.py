"""The coarse mesh that carries an exact sphere in the node path, and where it can; where Cycles' own
sphere primitive can stand for a sphere in the ray-traced paths (no bpy).

In analytic mode (docs/conventions.md, "Exact spheres") a sphere object is a coarse UV sphere whose
faces all lie outside the sphere; its material intersects the camera ray with the exact sphere and is
transparent where the ray misses it (nodes/sphere.py). Cycles then decides which surface a pixel shows
by the order of the proxies' faces along the ray, which is the order of the spheres themselves as
long as no other surface passes between a proxy and its sphere: `exact_objects` says where that holds.
"""

from __future__ import annotations

import numpy as np

from .camera import frame
from .polymesh import PolyMesh, uv_sphere
from .scene import Camera, Scene
from .vectors import dot, normalize

SEGMENTS, RINGS = 32, 16  # 512 faces, 64 times fewer than the 256 x 128 tessellation
# The faces' least distance from the centre, over the radius. Cycles' one sample lies 0.0005 px from the
# pixel centre the shader intersects (nodes/sphere.py), at most 0.005 px (its narrowest box filter):
# the gap keeps such a ray inside the proxy wherever the centre's ray meets the sphere, on spheres
# spanning two pixels or more.
GAP = 1.005


def _inscribed(segments: int, rings: int) -> float:
    """The least distance of a unit UV sphere's face planes from its centre."""
    mesh = uv_sphere(segments, rings)
    return float(np.min(np.sum(mesh.face_normals * mesh.face_centres, axis=-1)))


SCALE = GAP / _inscribed(SEGMENTS, RINGS)  # the proxy's vertex radius over the sphere's: 1.0148

# How far float32 may put Cycles' sample on a proxy, per camera-space coordinate, relative to |camera| + |P|:
# Cycles' hit (the camera's float32 location plus t d, d 2 u off) and its float32 world-to-camera
# transform (3 products and 3 sums on terms no larger than |P| and |camera|): 8 u (bounds.DEPTH, derived
# for the same transform there).
SAMPLE_ERROR = 8.0 * 2.0**-24
PIXEL_SHARE = 0.5  # past half a pixel, a sample may lie in a neighbour's square: that pixel's ray, not its own


def proxy_mesh(radius: float) -> PolyMesh:
    """A UV sphere around the origin whose every face is at least GAP x `radius` from it."""
    return uv_sphere(SEGMENTS, RINGS, SCALE * radius)


def camera_point(camera: Camera, point) -> np.ndarray:
    """A world point in Cycles' camera space (x right, y up, z the view depth), in float64."""
    loc, rot, forward = frame(camera)
    p = np.asarray(point, float) - loc
    return np.array([p @ rot[:, 0], p @ rot[:, 1], p @ forward])


def camera_to_world(camera: Camera) -> np.ndarray:
    """The rotation from Cycles' camera space to the world: columns right, up, forward."""
    _, rot, forward = frame(camera)
    return np.stack([rot[:, 0], rot[:, 1], forward], axis=-1)


def pixel_centres(camera: Camera) -> tuple[np.ndarray, np.ndarray, float]:
    """Each pixel centre's offset from the image centre in pixels, x right and y up, each (H, W, 1),
    and the pixel pitch: in the plane z = 1 (perspective) or in scene units (orthographic)."""
    w, h = camera.resolution
    x = np.arange(w)[None, :, None] + 0.5 - w / 2.0
    y = h / 2.0 - np.arange(h)[:, None, None] - 0.5
    ortho = camera.type == "ORTHO"
    pitch = camera.ortho_scale / w if ortho else 2.0 * np.tan(camera.fov_x / 2.0) / w
    return np.broadcast_to(x, (h, w, 1)), np.broadcast_to(y, (h, w, 1)), float(pitch)


def intersect(a, b, centre, radius, ortho: bool, near) -> dict:
    """The shader's intersection (nodes/sphere.py), operation for operation, on arrays or core.interval's
    intervals: the ray of Cycles' camera space through the pixel centre (a, b) (each (..., 1)) and the
    sphere of camera-space `centre` (..., 3) and `radius`. Returns "hit" (the ray meets it beyond `near`),
    "offset" (P - C, camera space), "sigma" (1 on the near root, -1 on the far one, where N = sigma
    offset / radius), "d" (the ray's unit direction) and "Z" (the view depth of P)."""
    cx, cy, cz = centre[..., 0:1], centre[..., 1:2], centre[..., 2:3]
    if ortho:  # from (a, b, 0) along (0, 0, 1); the shader's products by its 0 / 1 flags are exact
        qa = qb = np.zeros(np.shape(a))
        m = 1.0
    else:  # from the camera along q = (a, b, 1)
        qa, qb, m = a, b, cz
    ex, ey = cx - a * m, cy - b * m
    s = (qa * ex + qb * ey) / (qa * qa + (qb * qb + 1.0))
    h = np.concatenate([s * qa - ex, s * qb - ey, s], axis=-1)
    disc = radius * radius - dot(h, h)  # Haines et al.: r^2 - |h|^2, h the centre's offset from the ray
    met = disc >= 0.0
    root = np.sqrt(np.maximum(disc, 0.0))
    d = normalize(np.concatenate([qa, qb, np.ones(np.shape(a))], axis=-1))
    rise = root * d[..., 2:3]
    middle = cz + s
    front = middle - rise > near
    sigma = np.where(front, 1.0, -1.0)
    hit = np.where(met, np.where(middle + rise > near, 1.0, 0.0), 0.0)
    return {"hit": hit, "offset": h - d * (sigma * root), "sigma": sigma, "d": d, "Z": middle - sigma * rise}


def exact_materials(desc: Scene) -> set[str]:
    """The materials whose objects analytic mode shows as exact spheres: every object of the material
    is a sphere `exact_objects` clears (a material's graph is one for all its objects)."""
    clear = dict.fromkeys((ob.material for ob in desc.objects), True)
    for ob, ok in zip(desc.objects, exact_objects(desc), strict=True):
        clear[ob.material] &= ok
    return {key for key, ok in clear.items() if ok}


def exact_objects(desc: Scene) -> list[bool]:
    """Per object, whether the node path may show it as an exact sphere: it is a sphere and nothing can
    lie between its proxy's faces and the sphere along a camera ray.

    The node path shows the first face along the ray whose material does not let it through; a sphere's
    proxy lets the ray through only where it misses the sphere, so a sphere hit is taken at its proxy's
    face, before any surface lying between that face and the sphere. That can only happen to a surface
    inside the proxy: another object's bounding ball (a plane's square, a polygon mesh's sphere) within
    the proxy's vertex radius, unless it is a plane with the whole sphere on the camera's side of it (the
    slides' spheres resting on the ground), which the ray cannot cross before it reaches the sphere.
    """
    eye = frame(desc.camera)[0]
    out = []
    for k, ob in enumerate(desc.objects):
        if ob.shape != "sphere":
            out.append(False)
            continue
        centre, reach = np.asarray(ob.center, float), SCALE * ob.radius
        clear = True
        for j, other in enumerate(desc.objects):
            if j == k:
                continue
            if other.shape == "plane":
                clear &= not _plane_inside(other, centre, reach) or _same_side(other, centre, ob.radius, eye)
            else:
                clear &= np.linalg.norm(centre - np.asarray(other.center, float)) >= reach + other.radius
        out.append(bool(clear))
    return out


def primitive_objects(desc: Scene) -> list[bool]:
    """Per object, whether the ray-traced paths may show it as Cycles' sphere primitive (nodes/primitive.py),
    which rays meet only from outside: it is a sphere no ray can start inside. Not glass (k_t > 0: its
    refracted rays run inside), and all of it lies beyond the clip start in view depth (so no camera ray
    starts inside it, or sees its inside through the clip, as it does a mesh's). Every other ray starts on
    a surface a ray from the camera reached, so outside every opaque sphere: a point inside one is hidden
    behind its surface."""
    eye, _, forward = frame(desc.camera)
    return [
        ob.shape == "sphere"
        and desc.materials[ob.material].kt == 0.0
        and float((np.asarray(ob.center, float) - eye) @ forward) - ob.radius > desc.camera.clip_start
        for ob in desc.objects
    ]


def _plane_inside(plane, centre: np.ndarray, reach: float) -> bool:
    """Whether the plane's square comes within `reach` of `centre`."""
    half = plane.size / 2.0
    nearest = np.clip(centre[:2], np.asarray(plane.center[:2]) - half, np.asarray(plane.center[:2]) + half)
    return float(np.linalg.norm([*(centre[:2] - nearest), centre[2] - plane.center[2]])) < reach


def _same_side(plane, centre: np.ndarray, radius: float, eye: np.ndarray) -> bool:
    """Whether the whole sphere and the camera lie on one side of the plane (touching it allowed)."""
    height, eye_height = centre[2] - plane.center[2], eye[2] - plane.center[2]
    return abs(height) >= radius and height * eye_height > 0.0


def float32_limit(desc: Scene) -> str | None:
    """Why the node path cannot show some sphere exactly, in one line, or None: float32 may move Cycles'
    sample on its proxy by half a pixel or more, so the shader, which finds its pixel from the sample
    (nodes/sphere.py), would show a neighbour's ray (docs/conventions.md, "The node path's limits").

    The sample's camera-space x, y and z are off by up to SAMPLE_ERROR (|camera| + |P|); the tangent
    a = x / z then by that times (1 + |a|) / z, in pixels that over the pitch (orthographic: x over the
    pitch). |P| is at most |C| + the proxy's reach; z at least the sample's least view depth: the proxy's
    nearest point seen from outside it, else (a ray leaves a convex proxy beyond its closest approach to C)
    the closest approach of a ray meeting the sphere, and never less than the clip start."""
    eye = frame(desc.camera)[0]
    w, h = desc.camera.resolution
    pitch = pixel_centres(desc.camera)[2]
    ortho = desc.camera.type == "ORTHO"
    slope = 0.0 if ortho else pitch * float(np.hypot(w, h)) / 2.0  # |a| at the image's corners
    exact = exact_materials(desc)
    for k, ob in enumerate(desc.objects):
        if ob.material not in exact:
            continue
        centre = np.asarray(ob.center, float)
        reach, away = SCALE * ob.radius, float(np.linalg.norm(centre - eye))
        error = SAMPLE_ERROR * (float(np.linalg.norm(eye)) + float(np.linalg.norm(centre)) + reach)
        if ortho:
            pixels = error / pitch
        else:
            nearest = away - reach if away > reach else np.sqrt(max(away * away - ob.radius**2, 0.0))
            depth = max(desc.camera.clip_start, nearest / float(np.hypot(1.0, slope)))
            pixels = error * (1.0 + slope) / (depth * pitch)
        if pixels >= PIXEL_SHARE:
            return (
                f"objects[{k}] ({ob.name!r}): float32 may move its pixels' samples {pixels:.2g} px "
                f"({SAMPLE_ERROR / 2.0**-24:g} u of |camera| + |point| = {error:.3g} units), and {PIXEL_SHARE:g} px "
                "or more shows a neighbour's ray; bring the camera and the sphere nearer the origin, or use "
                "spheres=tessellated"
            )
    return None
