"""Exact spheres in the shader: the camera ray of each pixel centre intersected with the object's sphere,
as node arithmetic, on the coarse proxy mesh that encloses it (core/proxy.py).

The proxy's faces only start the shader; it rebuilds the ray through the pixel centre, intersects it
with the sphere (centre and radius: constants, or the object's own through Object Info and an object
attribute), and hands the local model the exact point, normal and view vector, the fog the exact view
depth. Where the ray misses the sphere the material is transparent (the ray goes on to what lies
behind), so coverage is the analytic coverage at each pixel centre; the point, normal and depth are
written as AOVs, which renderers/passes.py reads as the Position, Normal and Depth passes.

Everything is computed in Cycles' camera space (x right, y up, z the view depth), where the ray
through a pixel centre is q = (a, b, 1) with a and b small exact multiples of the pixel pitch, so the
intersection never forms a world-space ray from a far camera:
- a, b: Cycles' one sample lies 0.0005 px from the pixel centre (its narrowest box filter is 0.01 px
  wide); the sample's position, read back from the proxy's hit, is snapped to the centre when it lies
  within 0.01 px of it (always, at one sample per pixel; multisampling keeps its own samples);
- Haines et al. (Ray Tracing Gems, ch. 7): the discriminant r^2 - |h|^2 from the offset h of the
  centre C from the ray, h = s q - e with e = C - z_C q (the centre against the ray at its depth: small,
  so no cancellation of large terms) and s = (e.q) / (q.q);
- the visible root is the first with view depth beyond the clip start (0 for an orthographic camera,
  as core/reference.py), so a sphere cut by the clip start or around the camera shows its inside; the
  normal faces the viewer: (sigma h - sqrt(disc) d) / r, sigma = 1 on the near root, -1 on the far one.
"""

from __future__ import annotations

from dataclasses import dataclass

import bpy

from ..core import proxy
from ..core.fold import is_vector
from ..core.scene import Camera
from . import drivers
from .graph import Graph, Value

PROXY = "il_proxy"  # set on a proxy mesh's data: renderers/passes.py and the shading operator read it
POSITION, NORMAL, DEPTH = "il_position", "il_normal", "il_depth"  # the AOVs
AOVS = ((POSITION, "COLOR"), (NORMAL, "COLOR"), (DEPTH, "VALUE"))
SNAP = 0.01  # pixels: a sample this near its pixel centre is moved onto it


@dataclass(frozen=True)
class View:
    """The camera as the intersection reads it, each a constant or a socket."""

    pitch: Value  # one pixel: in the plane z = 1 (perspective) or in scene units (orthographic)
    half_width: Value  # W / 2, pixels
    half_height: Value  # H / 2
    ortho: Value  # 1 for an orthographic camera, else 0
    near: Value  # the view depth a visible point lies beyond: the clip start, 0 for orthographic


def constant_view(camera: Camera) -> View:
    """A description's camera as constants (the constant graphs)."""
    w, h = camera.resolution
    ortho = camera.type == "ORTHO"
    pitch = proxy.pixel_centres(camera)[2]
    return View(pitch, w / 2.0, h / 2.0, float(ortho), 0.0 if ortho else float(camera.clip_start))


def camera_point(camera: Camera, point) -> tuple[float, float, float]:
    """A world point in Cycles' camera space, in float64 (a constant graph's centre)."""
    return tuple(float(x) for x in proxy.camera_point(camera, point))


# Driven by the scene's camera and render settings (the live groups): enum values are their indices.
VIEW_SOURCES = {
    "kind": "camera.data.type",  # PERSP 0, ORTHO 1
    "angle_x": "camera.data.angle_x",
    "angle_y": "camera.data.angle_y",
    "sensor_fit": "camera.data.sensor_fit",  # AUTO 0, HORIZONTAL 1, VERTICAL 2
    "ortho_scale": "camera.data.ortho_scale",
    "clip": "camera.data.clip_start",
    "w": "render.resolution_x",
    "h": "render.resolution_y",
    "p": "render.resolution_percentage",
}
# The sensor spans the width (HORIZONTAL, or AUTO on a wide image) or the height (sensor height with
# VERTICAL, sensor width with AUTO on a tall one); addon/describe.py reads the camera the same way.
SPAN = "floor((h if sensor_fit == 2 else (w if sensor_fit == 1 or w >= h else h)) * p / 100)"
VIEW_EXPRESSIONS = {
    "pitch": f"(ortho_scale if kind == 1 else 2 * tan((angle_y if sensor_fit == 2 else angle_x) / 2)) / {SPAN}",
    "half_width": "floor(w * p / 100) / 2",
    "half_height": "floor(h * p / 100) / 2",
    "ortho": "kind == 1",
    "near": "clip * (kind == 0)",
}


def driven_view(g: Graph, tree: bpy.types.NodeTree, scene: bpy.types.Scene) -> View:
    """The scene's camera through drivers, so a camera or resolution edited after the build still holds."""
    names = list(VIEW_SOURCES)
    sources = [("SCENE", scene, VIEW_SOURCES[n]) for n in names]
    values = {}
    for key, expression in VIEW_EXPRESSIONS.items():
        node = g.node("ShaderNodeValue", f"camera: {key}")
        drivers.drive(tree, drivers.socket_path(node, node.outputs[0]), None, sources, expression, names=names)
        values[key] = drivers.unscaled(g, node.outputs[0], "float")
    return View(**values)


@dataclass(frozen=True)
class Hit:
    """The exact sphere as the camera ray through the pixel centre meets it; world space but Z."""

    hit: Value  # 1 where the ray meets the sphere beyond the clip start, else 0
    P: Value
    N: Value  # unit, facing the viewer
    V: Value  # unit, towards the viewer: minus the ray's direction
    Z: Value  # the view depth of P (S8)


def components(g: Graph, vector) -> tuple:
    node = g.node("ShaderNodeSeparateXYZ")
    g.feed(node.inputs[0], vector)
    return node.outputs["X"], node.outputs["Y"], node.outputs["Z"]


def _combine(g: Graph, x, y, z, label: str = ""):
    node = g.node("ShaderNodeCombineXYZ", label)
    for socket, value in zip(node.inputs, (x, y, z), strict=True):
        g.feed(socket, value)
    return node.outputs[0]


def _transform(g: Graph, vector, kind: str, source: str, target: str, label: str = ""):
    node = g.node("ShaderNodeVectorTransform", label, vector_type=kind, convert_from=source, convert_to=target)
    g.feed(node.inputs["Vector"], vector)  # by name: bpy 5.3 puts a light index input first
    return node.outputs[0]


def to_camera(g: Graph, point):
    """A world point (a socket) in Cycles' camera space, by Cycles' own float32 transform."""
    return _transform(g, point, "POINT", "WORLD", "CAMERA", label="C (camera)")


def _select(g: Graph, flag, a, b, label: str = ""):
    """a where flag is 1, b where it is 0, exactly: a flag + b (1 - flag)."""
    return g.math("MULTIPLY_ADD", a, flag, g.mul(b, g.math("SUBTRACT", 1.0, flag)), label=label)


def _snap(g: Graph, t, view: View, half, axis: str):
    """The sample's tangent-plane coordinate t moved to its pixel's centre, when it lies within SNAP of it."""
    pixel = g.math("MULTIPLY_ADD", t, g.math("DIVIDE", 1.0, view.pitch), half, label=f"{axis}, pixels")
    centre = g.add(g.math("FLOOR", pixel), 0.5, label=f"{axis} centre")
    close = g.math("LESS_THAN", g.math("ABSOLUTE", g.math("SUBTRACT", pixel, centre)), SNAP, label="at the centre")
    exact = g.mul(g.math("SUBTRACT", centre, half), view.pitch, label=f"{axis} of the centre")
    return _select(g, close, exact, t, label=axis)


def exact_hit(g: Graph, view: View, centre, centre_camera, radius) -> Hit:
    """The intersection on the proxy face being shaded (Geometry's Position): `centre` in world space,
    `centre_camera` in camera space, `radius`; each a constant or a socket."""
    sample = g.node("ShaderNodeNewGeometry", "Geometry").outputs["Position"]  # on Cycles' own ray
    x, y, z = components(g, _transform(g, sample, "POINT", "WORLD", "CAMERA"))
    persp = g.math("SUBTRACT", 1.0, view.ortho, label="perspective")
    depth_or_one = g.math("MULTIPLY_ADD", z, persp, view.ortho)  # exact: z times 1 plus 0, or z times 0 plus 1
    a = _snap(g, g.math("DIVIDE", x, depth_or_one), view, view.half_width, "a")
    b = _snap(g, g.math("DIVIDE", y, depth_or_one), view, view.half_height, "b")
    cx, cy, cz = centre_camera if is_vector(centre_camera) else components(g, centre_camera)
    # The ray: from the camera along q = (a, b, 1), or (orthographic) from (a, b, 0) along (0, 0, 1).
    qa, qb = g.mul(a, persp), g.mul(b, persp)
    m = g.math("MULTIPLY_ADD", cz, persp, view.ortho)  # the ray's offset at the centre's depth is (a, b) m
    ex = g.math("SUBTRACT", cx, g.mul(a, m), label="e_x")
    ey = g.math("SUBTRACT", cy, g.mul(b, m), label="e_y")
    qq = g.math("MULTIPLY_ADD", qa, qa, g.math("MULTIPLY_ADD", qb, qb, 1.0), label="q.q")
    s = g.math("DIVIDE", g.math("MULTIPLY_ADD", qa, ex, g.mul(qb, ey)), qq, label="s = e.q / q.q")
    h = _combine(g, g.math("MULTIPLY_ADD", s, qa, g.mul(ex, -1.0)), g.math("MULTIPLY_ADD", s, qb, g.mul(ey, -1.0)), s)
    disc = g.math("SUBTRACT", g.mul(radius, radius), g.vec("DOT_PRODUCT", h, h), label="r² − |h|² (Haines)")
    met = g.math("SUBTRACT", 1.0, g.math("LESS_THAN", disc, 0.0), label="disc ≥ 0")
    root = g.math("SQRT", g.math("MAXIMUM", disc, 0.0), label="√disc")
    d = g.vec("NORMALIZE", _combine(g, qa, qb, 1.0), label="d")
    rise = g.mul(root, components(g, d)[2], label="√disc d_z")
    middle = g.add(cz, s, label="depth of the ray's point nearest C")
    front = g.math("GREATER_THAN", g.math("SUBTRACT", middle, rise), view.near, label="near root beyond clip")
    hit = g.mul(met, g.math("GREATER_THAN", g.add(middle, rise), view.near), label="hit")
    sigma = g.math("MULTIPLY_ADD", front, 2.0, -1.0, label="σ")
    offset = g.vec("SUBTRACT", h, g.scale(d, g.mul(sigma, root)), label="P − C (camera)")
    Z = g.math("SUBTRACT", middle, g.mul(sigma, rise), label="Z")
    world = _transform(g, offset, "VECTOR", "CAMERA", "WORLD", label="P − C")
    P = g.vadd(centre, world, label="P")
    N = g.scale(world, g.math("DIVIDE", sigma, radius), label="N")
    V = g.scale(_transform(g, d, "VECTOR", "CAMERA", "WORLD"), -1.0, label="V")
    return Hit(hit, P, N, V, Z)


def output(g: Graph, color, hit: Hit) -> None:
    """Emission of `color` where the ray meets the sphere, transparent elsewhere; P, N and Z to the AOVs
    (zero where transparent: Cycles adds up AOV writes along the ray until its first opaque surface)."""
    emission = g.node("ShaderNodeEmission", "Emission")
    g.feed(emission.inputs["Color"], color)
    g.feed(emission.inputs["Strength"], 1.0)
    mix = g.node("ShaderNodeMixShader", "sphere or through")
    g.feed(mix.inputs[0], hit.hit)  # "Fac", or "Factor" in bpy 5.3
    g.feed(mix.inputs[1], g.node("ShaderNodeBsdfTransparent", "missed: through").outputs[0])
    g.feed(mix.inputs[2], emission.outputs[0])
    g.feed(g.node("ShaderNodeOutputMaterial", "Output").inputs["Surface"], mix.outputs[0])
    for (name, kind), value in zip(AOVS, (hit.P, hit.N, hit.Z), strict=True):
        aov = g.node("ShaderNodeOutputAOV", name)
        aov.aov_name = name
        if kind == "COLOR":
            g.feed(aov.inputs["Color"], g.scale(value, hit.hit))
        else:
            g.feed(aov.inputs["Value"], g.mul(value, hit.hit))
