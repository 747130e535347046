"""What building and rendering a scene needs of the add-on, without its interface: the properties and
the handler that keeps light rigs in step. A render worker, the OSL child process and a Dask worker
register this alone; ui/registration.py registers it first, then the preferences, operators and panels.
"""

import atexit

import bpy

from . import handlers, properties

MODULES = (properties, handlers)


def register():
    for module in MODULES:
        module.register()


def unregister():
    for module in reversed(MODULES):
        module.unregister()


def prepare() -> bool:
    """An empty file with the data side registered, where nothing of the add-on is yet (a fresh process);
    where it is (a Blender session, a test), the open file is left alone. True if it registered here."""
    if hasattr(bpy.types.Scene, properties.ATTRIBUTE):
        return False
    bpy.ops.wm.read_factory_settings(use_empty=True)
    register()
    atexit.register(unregister)  # bpy 4.2 crashes at exit while an add-on's classes are registered
    return True


def cap_render_threads(threads: int) -> None:
    """Give each of this process's renders `threads` threads: Cycles takes every core by default, and N
    workers each doing so slowed a 2-core sheet down 1.5x. The thread count changes no pixel (checked)."""

    @bpy.app.handlers.persistent
    def cap(scene, *_):
        scene.render.threads_mode = "FIXED"
        scene.render.threads = threads

    bpy.app.handlers.render_pre.append(cap)
