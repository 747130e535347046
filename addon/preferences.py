"""Add-on preferences: where renders and sheets go, and the defaults new scenes and renders use.

The output folder defaults to Blender's user folder for this add-on (the extension's own user
directory when installed as an extension), never the add-on's folder, which Blender replaces on
update. Code reads the preferences through the functions below, which fall back to the same defaults
while the add-on is registered without being enabled as an add-on (the test suite, the sample scripts).
"""

from __future__ import annotations

from pathlib import Path

import bpy

from ..core import presets

PACKAGE = __package__.rpartition(".")[0]  # the top-level package: "illumination_lab" or "bl_ext.<repo>.<id>"
ADDON_FOLDER = Path(__file__).resolve().parents[1]
FOLDER_NAME = "illumination_lab"  # under Blender's user data folder when not installed as an extension
DEFAULTS = {"resolution": presets.DEFAULT_RESOLUTION, "samples": 64}


class IlluminationLabPreferences(bpy.types.AddonPreferences):
    """Output folder for renders and comparison sheets, default render size and samples"""

    bl_idname = PACKAGE

    output_folder: bpy.props.StringProperty(
        name="Output Folder",
        description="Folder for renders and comparison sheets; empty uses this add-on's folder in Blender's "
        "user folder",
        subtype="DIR_PATH",
    )
    resolution: bpy.props.IntVectorProperty(
        name="Resolution",
        description="Width and height, in pixels, of slide scenes built from the panel",
        size=2,
        default=DEFAULTS["resolution"],
        min=1,
        max=8192,
    )
    samples: bpy.props.IntProperty(
        name="Samples",
        description="Samples per pixel for the renderers that take a sample count (the path-traced ones)",
        default=DEFAULTS["samples"],
        min=1,
        max=4096,
    )

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.prop(self, "output_folder")
        try:
            layout.label(text=f"Renders and sheets go to {output_folder(context)}", icon="FILE_FOLDER")
        except ValueError as err:
            layout.label(text=str(err), icon="ERROR")
        layout.prop(self, "resolution")
        layout.prop(self, "samples")


def get(context=None) -> IlluminationLabPreferences | None:
    """The preferences, or None while the add-on is registered without being enabled (no preferences)."""
    addon = (context or bpy.context).preferences.addons.get(PACKAGE)
    return None if addon is None else addon.preferences


def default_output_folder() -> Path:
    """This add-on's user folder: the extension's user directory, else one under Blender's user data."""
    try:
        return Path(bpy.utils.extension_path_user(PACKAGE, create=True))
    except ValueError:  # loaded from a checkout or as a legacy add-on: not an extension package
        return Path(bpy.utils.user_resource("DATAFILES", path=FOLDER_NAME, create=True))


def output_folder(context=None) -> Path:
    """Where renders and sheets go; ValueError for a chosen folder inside the add-on's own folder."""
    prefs = get(context)
    chosen = prefs.output_folder if prefs is not None else ""
    if not chosen:
        return default_output_folder()
    folder = Path(chosen).expanduser().resolve()  # preferences are global: no "//" relative to a file
    if folder == ADDON_FOLDER or ADDON_FOLDER in folder.parents:
        raise ValueError(f"output folder {folder} is inside the add-on's folder, which Blender replaces on update")
    return folder


def resolution(context=None) -> tuple[int, int]:
    prefs = get(context)
    return DEFAULTS["resolution"] if prefs is None else tuple(prefs.resolution)


def samples(context=None) -> int:
    prefs = get(context)
    return DEFAULTS["samples"] if prefs is None else prefs.samples


CLASSES = (IlluminationLabPreferences,)


register, unregister = bpy.utils.register_classes_factory(CLASSES)
