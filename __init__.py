"""Illumination Lab: the classic local illumination model as Blender shader nodes, beside ray tracing."""


def register():
    from .addon import registration

    registration.register()


def unregister():
    from .addon import registration

    registration.unregister()
