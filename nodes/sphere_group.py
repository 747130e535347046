"""IL Exact Sphere: the pixel centre's camera ray intersected with a sphere (nodes/sphere.py) as one
group, shared by every exact sphere's material (the live shading group and the constant graphs), so
each adds one node rather than the intersection's sixty."""

from __future__ import annotations

import bpy

from . import sphere
from .graph import Graph, add_socket, group_io
from .trees import build_group, current

EXACT_SPHERE = "IL Exact Sphere"
# The exact sphere group's inputs: socket name, kind, description, and the View field it carries.
EXACT_INPUTS = (
    ("Centre", "vector", "The sphere's centre, world space", None),
    ("Centre (camera)", "vector", "The sphere's centre in Cycles' camera space (x right, y up, z view depth)", None),
    ("Radius", "float", "The sphere's radius", None),
    ("Pixel Pitch", "float", "One pixel: in the plane z = 1 (perspective) or in scene units (orthographic)", "pitch"),
    ("Half Width", "float", "Half the image width, pixels", "half_width"),
    ("Half Height", "float", "Half the image height, pixels", "half_height"),
    ("Orthographic", "float", "1 for an orthographic camera, else 0", "ortho"),
    ("Near", "float", "The view depth a visible point lies beyond: the clip start (0 orthographic)", "near"),
)
EXACT_HIT = (
    ("Hit", "float", "1 where the pixel centre's ray meets the sphere beyond the clip start, else 0"),
    ("Position", "vector", "The exact point, world space"),
    ("Normal", "vector", "The exact unit normal, facing the viewer"),
    ("Incoming", "vector", "Unit vector towards the viewer: minus the pixel centre's ray"),
    ("Depth", "float", "The exact point's view depth (S8)"),
)


def exact_sphere_group() -> bpy.types.NodeTree:
    """IL Exact Sphere, built once in the current format."""
    if (tree := current(EXACT_SPHERE)) is not None:
        return tree

    def build(tree):
        for label, kind, description, _ in EXACT_INPUTS:
            add_socket(tree, label, kind, description=description)
        for label, kind, description in EXACT_HIT:
            add_socket(tree, label, kind, output=True, description=description)
        g = Graph(tree)
        gin, gout = group_io(tree)
        s = gin.outputs
        view = sphere.View(**{field: s[label] for label, _, _, field in EXACT_INPUTS if field})
        hit = sphere.exact_hit(g, view, s["Centre"], s["Centre (camera)"], s["Radius"])
        for (label, *_), value in zip(EXACT_HIT, (hit.hit, hit.P, hit.N, hit.V, hit.Z), strict=True):
            g.feed(gout.inputs[label], value)

    return build_group(EXACT_SPHERE, build)


def exact_sphere(g: Graph, view: sphere.View, centre, centre_camera, radius) -> sphere.Hit:
    """The exact sphere group's node in `g`'s tree, fed constants or sockets; its outputs as a Hit."""
    values = {"Centre": centre, "Centre (camera)": centre_camera, "Radius": radius}
    values |= {label: getattr(view, field) for label, _, _, field in EXACT_INPUTS if field}
    node = g.group(exact_sphere_group(), "exact sphere", **values)
    return sphere.Hit(*(node.outputs[label] for label, *_ in EXACT_HIT))


def shaded_sphere(g: Graph, tree, scene) -> sphere.Hit:
    """The exact sphere of the object being shaded: its world location, its radius as built times its
    largest scale (as addon/describe.py reads it), the scene's camera; all live."""
    centre = g.node("ShaderNodeObjectInfo", "Self").outputs["Location"]
    built = g.node("ShaderNodeAttribute", "radius", attribute_type="OBJECT", attribute_name="illumination_lab.radius")
    scale = g.node("ShaderNodeAttribute", "scale", attribute_type="OBJECT", attribute_name="scale")
    x, y, z = sphere.components(g, scale.outputs["Vector"])
    radius = g.mul(built.outputs["Fac"], g.math("MAXIMUM", g.math("MAXIMUM", x, y), z), label="r")
    view = sphere.driven_view(g, tree, scene)
    return exact_sphere(g, view, centre, sphere.to_camera(g, centre), radius)
