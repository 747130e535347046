"""Build a Blender scene from a scene description, replacing what an earlier build made.

Everything is created first and the previous build is removed only once the new one is complete;
if anything fails, what was created is removed again and the scene is left as it was.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum

import bpy
import numpy as np
from mathutils import Matrix

from ..core import parameters, proxy
from ..core.reflection import TERMS
from ..core.scene import Scene
from ..nodes import bsdf, constant, light_groups, planar_shadows, primitive, trees
from ..nodes.material import bind_mesh_shading, drive_from, illumination_node, make_material, models_of, read_material
from ..nodes.shading_groups import mesh_shading_group, shading_group, shading_group_key
from . import blender_mesh
from .properties import ATTRIBUTE

COLLECTION = "Illumination Lab"
LAB_SCENE = "Illumination Lab"
SCRATCH_SCENE = "IL Render"
BLENDER_LIGHT_TYPES = {kind: blender for blender, kind in light_groups.BLENDER_LIGHT_KINDS.items()}


class Materials(StrEnum):
    """What the objects' materials compute."""

    NODES = "nodes"  # the local model as node graphs (nodes/), shown through an Emission shader
    BSDF = "bsdf"  # term-matched BSDFs (nodes/bsdf.py) for the ray-traced paths


class Graphs(StrEnum):
    """How the node path's graphs are built."""

    LIVE = "live"  # groups driven by the scene's lights and settings: edits reach the render
    CONSTANT = "constant"  # one graph per material with every value a constant, for one render (nodes/constant.py)


class Spheres(StrEnum):
    """How a build shows an object of shape "sphere"."""

    # The exact sphere: node materials intersect it in the shader on a coarse proxy mesh (nodes/sphere.py);
    # Cycles' BSDF materials make it Cycles' own sphere primitive (nodes/primitive.py) where no ray can
    # start inside it, keeping the mesh elsewhere
    ANALYTIC = "analytic"
    TESSELLATED = "tessellated"  # the object's segments x rings mesh


class Shadows(StrEnum):
    """The node path's shadows (S16)."""

    NONE = "none"  # the local model: no light is ever blocked
    RAYS = "rays"  # each light times its ray-traced visibility (OSL, renderers/local_shadow.py)
    PROJECTED = "projected"  # planar shadow polygons cast from the light onto the ground (S16a)


@dataclass(frozen=True)
class BuildSpec:
    """Which scene to build from a description: what its materials compute and with what."""

    materials: Materials = Materials.NODES
    graphs: Graphs = Graphs.LIVE  # node materials only
    shadows: Shadows = Shadows.NONE  # node materials only
    ambient: bsdf.Ambient = bsdf.Ambient.LOCAL  # BSDF materials only: the ambient emission and who sees it
    traced_bounces: int = 0  # TRACED ambient: the render's bounce limit, beyond which S18 traces nothing
    light_trees: bool = True  # BSDF materials: Cycles light node trees; off (EEVEE) folds the first light in
    # None: analytic for node materials without shadows and for Cycles' BSDF materials; tessellated for the
    # node path's shadow rays and projections (S16a) and for EEVEE, which has no exact sphere
    spheres: Spheres | None = None

    def __post_init__(self):
        nodes = self.materials == Materials.NODES
        exact = self.shadows == Shadows.NONE if nodes else self.light_trees
        if self.spheres is None:
            object.__setattr__(self, "spheres", Spheres.ANALYTIC if exact else Spheres.TESSELLATED)
        elif self.spheres == Spheres.ANALYTIC and not exact:
            raise ValueError("analytic spheres apply to node materials without shadows and to Cycles' BSDFs")
        if not nodes and (self.graphs != Graphs.LIVE or self.shadows != Shadows.NONE):
            raise ValueError("graphs and shadows apply to node materials only")
        if nodes and (self.ambient != bsdf.Ambient.LOCAL or not self.light_trees):
            raise ValueError("the ambient's kind and light trees apply to BSDF materials only")
        if self.graphs == Graphs.CONSTANT and self.shadows != Shadows.NONE:
            raise ValueError("constant graphs take no shadows")


LIVE_NODES = BuildSpec()


def lab_scene() -> bpy.types.Scene:
    """The scene slide scenes are built in (created on first use), so other scenes are never touched."""
    return bpy.data.scenes.get(LAB_SCENE) or bpy.data.scenes.new(LAB_SCENE)


def scratch_scene() -> bpy.types.Scene:
    """The scene render-only builds go into (Cycles paths, constant graphs), so the lab scene a user
    edits is never replaced by a render; its node groups carry its name, apart from the lab's."""
    scene = bpy.data.scenes.get(SCRATCH_SCENE)
    if scene is None:
        scene = bpy.data.scenes.new(SCRATCH_SCENE)
        scene["il_group_suffix"] = f" [{SCRATCH_SCENE}]"
    return scene


def built_collection(scene: bpy.types.Scene) -> bpy.types.Collection | None:
    return next((c for c in scene.collection.children if c.get("il_built")), None)


def build_scene(desc: Scene, scene: bpy.types.Scene, spec: BuildSpec = LIVE_NODES) -> bpy.types.Collection:
    """Make `scene` show `desc`: camera, lights, objects and their materials as `spec` says, settings,
    black world."""
    created: list[tuple[bpy.types.ID, str]] = []  # every new block and the name it should end up with
    old = built_collection(scene)
    saved = _scene_state(scene)
    coll = _new(created, bpy.data.collections, COLLECTION)
    coll["il_built"] = True
    scene.collection.children.link(coll)
    if old is not None:
        scene.collection.children.unlink(old)
    try:
        _build_into(desc, scene, coll, created, spec)
    except BaseException:
        scene.collection.children.unlink(coll)
        for block, _ in reversed(created):
            _remove(block)
        if old is not None:
            scene.collection.children.link(old)
        _restore_scene_state(scene, saved)
        if spec.materials == Materials.NODES:
            _rebuild_light_rigs(scene)  # bound to the lights that are back
        raise
    if old is not None:
        remove_collection(old)
    for block, name in created:  # the old blocks are gone: take their names
        block.name = name
    if spec.materials == Materials.NODES:
        _rebuild_light_rigs(scene)  # their nodes are named after the lights
    return coll


def _rebuild_light_rigs(scene) -> None:
    for rig in light_groups.rigs(scene):
        light_groups.rebuild_rig(scene, rig)
    trees.purge_unused()


def _scene_state(scene) -> dict:
    settings = getattr(scene, ATTRIBUTE)
    r = scene.render
    return {
        "settings": {
            p.identifier: _copy(getattr(settings, p.identifier))
            for p in settings.bl_rna.properties
            if p.identifier != "rna_type"
        },
        "camera": scene.camera,
        "world": scene.world,
        "resolution": (r.resolution_x, r.resolution_y, r.resolution_percentage),
    }


def _copy(value):
    return value if isinstance(value, bool | int | float | str) else tuple(value)


def _restore_scene_state(scene, saved: dict) -> None:
    settings = getattr(scene, ATTRIBUTE)
    for key, value in saved["settings"].items():
        setattr(settings, key, value)
    scene.camera, scene.world = saved["camera"], saved["world"]
    r = scene.render
    r.resolution_x, r.resolution_y, r.resolution_percentage = saved["resolution"]


def remove_collection(coll: bpy.types.Collection) -> None:
    """Delete a built collection with its objects and whatever data only they used."""
    data = {o.data for o in coll.objects if o.data is not None}
    data |= {s.material for o in coll.objects for s in o.material_slots if s.material is not None}
    data |= {m.node_group for o in coll.objects for m in o.modifiers if m.type == "NODES" and m.node_group}
    for obj in list(coll.objects):
        bpy.data.objects.remove(obj)
    for block in data:
        if block.users == 0:
            _remove(block)
    bpy.data.collections.remove(coll)


def _new(created: list, collection, name: str, *args):
    block = collection.new(name, *args)
    created.append((block, name))
    return block


def _remove(block: bpy.types.ID) -> None:
    try:
        bpy.data.batch_remove([block])
    except ReferenceError:  # already removed together with its owner
        return


def _build_into(desc: Scene, scene, coll, created, spec: BuildSpec) -> None:
    settings = getattr(scene, ATTRIBUTE)
    _camera(desc, scene, coll, created)
    for light in desc.lights:
        data = _light(light, coll, created)
        if spec.materials == Materials.BSDF and spec.light_trees:
            bsdf.light_tree(data, light, desc.options)
    settings.ambient = desc.ambient
    for term in parameters.TERMS:
        setattr(settings, f"use_{term}", getattr(desc.options, term))
    settings.saturation = desc.options.saturation.upper()
    settings.use_fog = desc.fog.enabled
    for key in parameters.FOG:
        setattr(settings, key, getattr(desc.fog, key))
    settings.fog_color = desc.fog.color

    shapes = {ob.material: ob.shape for ob in desc.objects}
    exact = exact_materials(desc, spec)
    materials, own, mesh_shading = {}, {}, {}
    if spec.materials == Materials.NODES:
        mesh_shading = _node_materials(desc, scene, shapes, spec, materials, own, exact, created)
    else:
        compensate = desc.lights[0] if not spec.light_trees and desc.lights else None
        for key, m in desc.materials.items():
            materials[key] = bsdf.bsdf_material(
                key, m, desc.ambient, desc.options, spec.ambient, compensate, spec.traced_bounces
            )
            created.append((materials[key], key))
    meshes = {}
    points = primitive_objects(desc, spec)
    for index, ob in enumerate(desc.objects, start=1):
        shape = ("plane", ob.size) if ob.shape == "plane" else ("sphere", ob.segments, ob.rings, ob.radius)
        if ob.material in exact:
            shape = ("proxy", ob.radius)
        if points[index - 1]:
            shape = ("point",)
        if shape not in meshes:
            if shape[0] == "point":
                name = "IL Sphere Point"
                meshes[shape] = bpy.data.meshes.new(name)  # no vertices: its modifier makes the point
            elif ob.shape == "plane":
                name = f"IL Plane {ob.size:g}"
                meshes[shape] = blender_mesh.plane_mesh(name, ob.size)
            elif shape[0] == "proxy":
                name = f"IL Sphere Proxy {ob.radius:g}"
                meshes[shape] = blender_mesh.proxy_mesh(name, ob.radius)
            else:
                name = f"IL Sphere {ob.segments}x{ob.rings}"
                meshes[shape] = blender_mesh.sphere_mesh(name, ob.segments, ob.rings, ob.radius)
            meshes[shape].materials.append(None)  # one slot, filled per object: like shapes share the mesh
            created.append((meshes[shape], name))
        obj = _new(created, bpy.data.objects, ob.name, meshes[shape])
        coll.objects.link(obj)
        obj.location = ob.center
        obj.pass_index = index  # the object-index pass tells the reference which object a pixel shows
        slot = obj.material_slots[0]
        slot.link = "OBJECT"
        slot.material = own.get(ob.name) or materials[ob.material]
        if ob.shape == "mesh" and spec.materials == Materials.NODES:
            bind_mesh_shading(obj, mesh_shading[ob.material], materials[ob.material], scene.camera)
        if points[index - 1]:
            tree = primitive.sphere_primitive(obj, ob.radius, slot.material)
            created.append((tree, tree.name))
        tag = getattr(obj, ATTRIBUTE)
        tag.shape, tag.radius, tag.segments, tag.rings, tag.size = (
            ob.shape.upper(),
            ob.radius,
            ob.segments,
            ob.rings,
            ob.size,
        )

    if spec.shadows == Shadows.PROJECTED:
        _planar_shadows(desc, scene, coll, created, materials)

    world = scene.world or _new(created, bpy.data.worlds, "IL World")
    world.color = (0.0, 0.0, 0.0)
    world.cycles.sampling_method = "NONE"  # a black world lights nothing: never spend light samples on it
    if world.node_tree is not None:
        for node in world.node_tree.nodes:
            if node.type == "BACKGROUND":
                node.inputs["Color"].default_value = (0.0, 0.0, 0.0, 1.0)
    scene.world = world
    scene.render.resolution_x, scene.render.resolution_y = desc.camera.resolution
    scene.render.resolution_percentage = 100


def exact_materials(desc: Scene, spec: BuildSpec) -> set[str]:
    """The materials whose objects the build shows as exact spheres in the shader: analytic mode with node
    materials, and every object of the material a sphere that core/proxy.py clears (the others keep their
    tessellated mesh)."""
    exact = spec.spheres == Spheres.ANALYTIC and spec.materials == Materials.NODES
    return proxy.exact_materials(desc) if exact else set()


def primitive_objects(desc: Scene, spec: BuildSpec) -> list[bool]:
    """Per object, whether the build makes it Cycles' sphere primitive: analytic mode with BSDF materials,
    and a sphere core/proxy.py clears for it (the others keep their tessellated mesh)."""
    exact = spec.spheres == Spheres.ANALYTIC and spec.materials == Materials.BSDF
    return proxy.primitive_objects(desc) if exact else [False] * len(desc.objects)


def _node_materials(
    desc: Scene, scene, shapes: dict, spec: BuildSpec, materials: dict, own: dict, exact: set, created: list
) -> dict:
    """The node path's materials into `materials` (and `created`), live groups (one per shading and pair
    of reflection models in use) or constant graphs; a constant graph of an exact sphere holds its
    centre, so each such object gets its own copy, in `own` by object name. Returns each polygon mesh
    material's shading group."""
    shadowed = spec.shadows == Shadows.RAYS
    mesh_shading, shading_groups, mesh_groups = {}, {}, {}
    for key, m in desc.materials.items():
        shape = shapes.get(key, "sphere")
        if spec.graphs == Graphs.CONSTANT and shape != "mesh" and constant.worthwhile(desc, key):
            if key in exact:
                users = [ob for ob in desc.objects if ob.material == key]
                for k, ob in enumerate(users):
                    name = key if k == 0 else f"{key} ({ob.name})"
                    own[ob.name] = constant.constant_material(name, desc, key, exact=ob)
                    created.append((own[ob.name], name))
                continue
            materials[key] = constant.constant_material(key, desc, key)
            created.append((materials[key], key))
            continue
        models = tuple(getattr(m, t) for t in TERMS)
        shading = shading_group_key(m.shading, shape, exact=key in exact)
        if (shading, models) not in shading_groups:
            # Flat and Gouraud sum their lights per face or vertex: shadow rays cannot apply to them.
            rays = shadowed and shading in ("per-pixel", "per-pixel-mesh")
            shading_groups[shading, models] = shading_group(scene, shading, models, rays)
        if shape == "mesh":
            if models not in mesh_groups:
                mesh_groups[models] = mesh_shading_group(scene, models)
            mesh_shading[key] = mesh_groups[models]
        materials[key] = make_material(key, m, shading_groups[shading, models])
        created.append((materials[key], key))
    return mesh_shading


SHADOW_PASS_INDEX = 1000  # the planar shadow object's object index, told apart from the described objects


def _planar_shadows(desc: Scene, scene, coll, created, materials) -> None:
    """S16a: one object whose geometry nodes project every caster from the first light onto the ground."""
    grounds = [ob for ob in desc.objects if ob.shape == "plane"]
    if not grounds or not desc.lights:
        raise ValueError("planar shadows need a ground (an object of shape 'plane') and a light")
    objects = {o.pass_index: o for o in coll.objects if o.type == "MESH"}
    index = {ob.name: k for k, ob in enumerate(desc.objects, start=1)}
    ground = objects[index[grounds[0].name]]
    casters = [objects[index[ob.name]] for ob in desc.objects if ob.shape != "plane"]
    light = next(o for o in coll.objects if o.type == "LIGHT" and o.name.startswith(desc.lights[0].name))
    source = materials[grounds[0].material]
    models = models_of(illumination_node(source))
    shadow = make_material(f"{source.name} shadow", read_material(source), shading_group(scene, "shadow", models))
    created.append((shadow, shadow.name))
    drive_from(shadow, source)
    tree = planar_shadows.planar_shadow_group(casters, light, ground, shadow)
    mesh_data = _new(created, bpy.data.meshes, planar_shadows.PLANAR_SHADOWS)
    mesh_data.materials.append(shadow)
    obj = _new(created, bpy.data.objects, planar_shadows.PLANAR_SHADOWS, mesh_data)
    coll.objects.link(obj)
    obj.pass_index = SHADOW_PASS_INDEX
    modifier = obj.modifiers.new(planar_shadows.PLANAR_SHADOWS, "NODES")
    modifier.node_group = tree  # it reads casters, light and ground through Object Info: live as they move


def far_clip(desc: Scene) -> float:
    """The camera's clip end: twice the farthest any object reaches from the camera (a sphere's proxy, a
    plane's corner), and at least Blender's 1000. The references clip at the start only; a fixed end of
    1000 cut a sphere 2000 away out of every Blender render."""
    eye = np.asarray(desc.camera.matrix_world, float)[:3, 3]
    reach = [
        float(np.linalg.norm(np.asarray(ob.center, float) - eye))
        + (ob.size / math.sqrt(2.0) if ob.shape == "plane" else proxy.SCALE * ob.radius)
        for ob in desc.objects
    ]
    return max(1000.0, 10.0 * desc.camera.clip_start, 2.0 * max(reach, default=0.0))


def _camera(desc: Scene, scene, coll, created) -> None:
    c = desc.camera
    data = _new(created, bpy.data.cameras, "IL Camera")
    data.type = c.type
    data.sensor_fit = "HORIZONTAL"
    data.angle_x = c.fov_x  # an orthographic camera keeps its angle too, for a switch to perspective
    data.ortho_scale = c.ortho_scale
    data.clip_start = c.clip_start
    data.clip_end = far_clip(desc)
    obj = _new(created, bpy.data.objects, "IL Camera", data)
    coll.objects.link(obj)
    place(obj, c.matrix_world)
    scene.camera = obj


def place(obj: bpy.types.Object, matrix) -> None:
    """Give `obj` the world matrix `matrix`, then its location, XYZ Euler rotation and scale worked out in
    float64: Blender's own float32 split of a matrix_world was up to 1.2e-4 rad off near a quarter turn
    about Y, and the next evaluation recomposes the matrix from them."""
    obj.matrix_world = Matrix(matrix)  # right at once, before any evaluation
    m = np.asarray(matrix, float)
    scale = np.linalg.norm(m[:3, :3], axis=0)
    R = m[:3, :3] / scale
    if np.linalg.det(R) < 0:  # a mirror: one negative scale, as Blender keeps it
        scale[0], R[:, 0] = -scale[0], -R[:, 0]
    obj.location = m[:3, 3]
    obj.rotation_euler = (
        math.atan2(R[2, 1], R[2, 2]),
        math.atan2(-R[2, 0], math.hypot(R[0, 0], R[1, 0])),
        math.atan2(R[1, 0], R[0, 0]),
    )
    obj.scale = scale


def aim(direction) -> tuple[float, float, float]:
    """XYZ Euler angles (a, b, 0) that turn a light's -Z axis onto `direction`: Ry(b) Rx(a) (0, 0, -1) =
    (-cos a sin b, sin a, -cos a cos b), so a = atan2(y, |(x, z)|), b = atan2(-x, -z). Worked out in float64:
    mathutils' float32 track quaternion was 1.4e-6 rad off near a half turn (tests/test_describe.py)."""
    x, y, z = direction
    return (math.atan2(y, math.hypot(x, z)), math.atan2(-x, -z), 0.0)


def _light(light, coll, created) -> None:
    data = _new(created, bpy.data.lights, light.name, BLENDER_LIGHT_TYPES[light.type])
    power = max(light.color)
    data.energy = power
    data.color = [x / power for x in light.color] if power > 0 else (1.0, 1.0, 1.0)
    data.shadow_soft_size = 0.0  # a point source (S12); matters only to the ray-traced paths
    if hasattr(data, "use_soft_falloff"):  # Blender 4.0+ softens point lights near the source by default
        data.use_soft_falloff = False
    if light.type == "directional":
        data.angle = 0.0  # a sun of no angular size: parallel rays
    if light.type == "spot":
        data.spot_size = 2.0 * light.spot_angle
        data.spot_blend = 0.0
    settings = getattr(data, ATTRIBUTE)
    for key in parameters.LIGHT:
        setattr(settings, key, getattr(light, key))
    obj = _new(created, bpy.data.objects, light.name, data)
    coll.objects.link(obj)
    obj.location = light.location
    obj.rotation_euler = aim(light.direction)
    return data
