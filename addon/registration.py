"""register() and unregister() for the whole add-on: each module adds its classes, removes them in reverse."""

from ..operators import scene as scene_operators
from . import handlers, properties

MODULES = (properties, scene_operators, handlers)


def register():
    for module in MODULES:
        module.register()


def unregister():
    for module in reversed(MODULES):
        module.unregister()
