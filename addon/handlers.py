"""Keep the light rig in step with the scene: adding, deleting or retyping a light rebuilds IL Lights.

Moving or editing a light needs nothing here: drivers carry those changes. Only the set of lights
and their types change the graph's shape, and a signature of both tells when that happened.
"""

import bpy

from ..nodes import groups


@bpy.app.handlers.persistent
def sync_light_rig(scene, depsgraph=None):
    model = groups.current(groups.MODEL)
    rig = bpy.data.node_groups.get(groups.LIGHTS)
    if model is None or rig is None or model.get("il_scene") != scene.name:
        return
    if rig.get("il_signature") != groups.lights_signature(scene):
        groups.lights_group(scene)


def register():
    bpy.app.handlers.depsgraph_update_post.append(sync_light_rig)


def unregister():
    bpy.app.handlers.depsgraph_update_post.remove(sync_light_rig)
