"""register() and unregister() for the whole add-on: each module adds its classes, removes them in reverse."""

from ..operators import fog, render, shading, sheet
from ..operators import scene as scene_operators
from . import handlers, panels, preferences, properties

MODULES = (properties, preferences, scene_operators, shading, fog, render, sheet, panels, handlers)


def register():
    for module in MODULES:
        module.register()


def unregister():
    for module in reversed(MODULES):
        module.unregister()
