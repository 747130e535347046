"""register() and unregister() for the whole add-on: each module adds its classes, removes them in reverse."""

from ..addon import preferences, session
from ..operators import (
    build_scene,
    compare_models,
    convert_material,
    fog,
    inspect_pixel,
    lobe,
    match_model,
    reflection_model,
    render_view,
    shading,
    sheet,
)
from . import panels

MODULES = (
    session,  # the data side: properties, the light-rig handler
    preferences,
    build_scene,
    shading,
    reflection_model,
    fog,
    render_view,
    sheet,
    match_model,
    convert_material,
    compare_models,
    lobe,
    inspect_pixel,
    panels,
)


def register():
    for module in MODULES:
        module.register()


def unregister():
    for module in reversed(MODULES):
        module.unregister()
