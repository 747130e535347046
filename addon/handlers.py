"""Keep the light rigs in step with the scene: adding, deleting or retyping a light rebuilds them.

Moving or editing a light needs nothing here: drivers carry those changes. Only the set of lights
and their types change the graphs' shape, and a signature of both tells when that happened.
"""

import bpy

from ..nodes import light_groups


@bpy.app.handlers.persistent
def sync_light_rigs(scene, depsgraph=None):
    if light_groups.rigs(scene):
        light_groups.sync_lights(scene)


def register():
    bpy.app.handlers.depsgraph_update_post.append(sync_light_rigs)


def unregister():
    bpy.app.handlers.depsgraph_update_post.remove(sync_light_rigs)
