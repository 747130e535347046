"""Read a Blender scene back as a scene description: what was actually rendered, edits included."""

from __future__ import annotations

import math

import bpy
from mathutils import Vector

from ..core import parameters
from ..core.scene import Camera, Fog, Light, Object, Options, Scene
from ..nodes.light_groups import BLENDER_LIGHT_KINDS, scene_lights
from ..nodes.material import illumination_node, read_material
from .properties import ATTRIBUTE


def resolution(scene: bpy.types.Scene) -> tuple[int, int]:
    r = scene.render
    return (r.resolution_x * r.resolution_percentage // 100, r.resolution_y * r.resolution_percentage // 100)


def evaluated(scene: bpy.types.Scene) -> bpy.types.Depsgraph:
    """The scene's depsgraph, evaluated: the world matrices of objects built or moved since the last
    evaluation. Read them from its evaluated copies: after a build that switches the window to the
    scene, bpy 4.2 leaves the objects' own matrix_world at the identity (measured)."""
    with bpy.context.temp_override(scene=scene, view_layer=scene.view_layers[0]):
        return bpy.context.evaluated_depsgraph_get()


def camera(scene: bpy.types.Scene, depsgraph: bpy.types.Depsgraph) -> Camera:
    if scene.camera is None:
        raise ValueError(f"scene {scene.name!r} has no camera")
    obj = scene.camera.evaluated_get(depsgraph)
    cam = obj.data
    w, h = resolution(scene)
    fit_height = cam.sensor_fit == "VERTICAL" or (cam.sensor_fit == "AUTO" and h > w)
    sensor = cam.sensor_height if cam.sensor_fit == "VERTICAL" else cam.sensor_width
    widen = w / h if fit_height else 1.0  # the fitted size spans the height: scale it to the width
    return Camera(
        matrix_world=tuple(tuple(float(x) for x in row) for row in obj.matrix_world),
        type="ORTHO" if cam.type == "ORTHO" else "PERSP",
        fov_x=2.0 * math.atan(sensor / (2.0 * cam.lens) * widen),
        ortho_scale=cam.ortho_scale * widen,
        resolution=(w, h),
        clip_start=cam.clip_start,
    )


def light(obj: bpy.types.Object, world) -> Light:
    """The light `obj` whose world matrix is `world`."""
    data = obj.data
    power = 0.0 if obj.hide_render else data.energy
    direction = (world.to_3x3() @ Vector((0.0, 0.0, -1.0))).normalized()
    settings = getattr(data, ATTRIBUTE)
    return Light(
        name=obj.name,
        type=BLENDER_LIGHT_KINDS[data.type],
        location=tuple(world.translation),
        direction=tuple(direction),
        color=tuple(power * c for c in data.color),
        spot_angle=data.spot_size / 2.0 if data.type == "SPOT" else Light.spot_angle,
        **{k: getattr(settings, k) for k in parameters.LIGHT},
    )


def described_objects(scene: bpy.types.Scene) -> list[bpy.types.Object]:
    """The built spheres that carry a slide material, sorted by name."""
    return sorted(
        (
            o
            for o in scene.objects
            if getattr(o, ATTRIBUTE).shape != "NONE" and illumination_node(o.active_material) is not None
        ),
        key=lambda o: o.name,
    )


def describe(scene: bpy.types.Scene) -> Scene:
    """The scene description of `scene`: its camera, built spheres, their materials, lights and settings.

    Objects are listed by name; `described_objects` gives the Blender objects in the same order.
    """
    depsgraph = evaluated(scene)
    objects, materials = [], {}
    for obj in described_objects(scene):
        tag = getattr(obj, ATTRIBUTE)
        mat = obj.active_material
        materials[mat.name] = read_material(mat)
        world = obj.evaluated_get(depsgraph).matrix_world
        objects.append(
            Object(
                name=obj.name,
                material=mat.name,
                shape=tag.shape.lower(),
                center=tuple(world.translation),
                radius=tag.radius * max(world.to_scale()),
                segments=tag.segments,
                rings=tag.rings,
                size=tag.size * max(world.to_scale()),
            )
        )
    s = getattr(scene, ATTRIBUTE)
    return Scene(
        camera=camera(scene, depsgraph),
        objects=objects,
        materials=materials,
        lights=[light(o, o.evaluated_get(depsgraph).matrix_world) for o in scene_lights(scene)],
        ambient=tuple(s.ambient),
        fog=Fog(enabled=s.use_fog, color=tuple(s.fog_color), **{k: getattr(s, k) for k in parameters.FOG}),
        options=Options(saturation=s.saturation.lower(), **{t: getattr(s, f"use_{t}") for t in parameters.TERMS}),
    )
