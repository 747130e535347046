"""Run in fresh bpy processes by test_extension.py, sharing one BLENDER_USER_RESOURCES:

    python extension_roundtrip.py install -- ZIP   install and enable the zip, save the preferences, run every operator
    python extension_roundtrip.py restart          the next session: enabled at startup, its wheel first on sys.path;
                                                   build a sheet with it, then disable and uninstall

Blender appends the wheels' site-packages to sys.path in the session that installs them, and puts it
before the other site-packages from the next start on; so the wheel is checked after a restart.
Each step prints "FACT key value" lines for the test to check, then "<STEP> OK".
"""

import json
import os
import sys
from pathlib import Path

import bpy

PACKAGE = "bl_ext.user_default.illumination_lab"
step = sys.argv[1]
repos = bpy.context.preferences.extensions.repos
index = next(i for i, r in enumerate(repos) if r.module == "user_default")


def fact(key, value):
    print("FACT", key, json.dumps(value), flush=True)


def outputs():
    folder = sys.modules[f"{PACKAGE}.addon.preferences"].output_folder()
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*") if p.is_file())


if step == "install":
    zip_path = sys.argv[sys.argv.index("--") + 1]
    installed = bpy.ops.extensions.package_install_files(filepath=zip_path, repo="user_default", enable_on_install=True)
    assert installed == {"FINISHED"} and PACKAGE in bpy.context.preferences.addons
    prefs = bpy.context.preferences.addons[PACKAGE].preferences
    prefs.resolution, prefs.samples = (48, 24), 1
    bpy.ops.wm.save_userpref()
    fact("output_folder", str(sys.modules[f"{PACKAGE}.addon.preferences"].output_folder()))
    fact("extension_user", bpy.utils.extension_path_user(PACKAGE))
    fact("panels", sorted(n for n in dir(bpy.types) if n.endswith("PT_illumination_lab")))
    assert bpy.ops.illumination_lab.build_slide_scene(preset="shading") == {"FINISHED"}
    scene = bpy.data.scenes["Illumination Lab"]
    fact("resolution", [scene.render.resolution_x, scene.render.resolution_y])
    scene.view_layers[0].objects.active = scene.objects["Centre"]
    assert bpy.ops.illumination_lab.set_shading(shading="FLAT") == {"FINISHED"}
    model = scene.objects["Centre"].active_material.node_tree.nodes["Illumination Model"]
    fact("centre_group", model.node_tree.name)
    assert bpy.ops.illumination_lab.fog_from_view() == {"FINISHED"}
    fact("fog", [scene.illumination_lab.z_a, scene.illumination_lab.z_b])
    for renderer in ("nodes", "reference"):
        assert bpy.ops.illumination_lab.render_view(renderer=renderer) == {"FINISHED"}
    fact("outputs", outputs())
else:
    bpy.ops.wm.read_userpref()  # what Blender does at startup (the bpy module starts from factory settings)
    assert PACKAGE in bpy.context.preferences.addons  # enabled again from the saved preferences
    import flip_evaluator
    import OpenImageIO

    fact("oiio", OpenImageIO.__file__)
    fact("flip", flip_evaluator.__file__)
    fact("oiio_version", OpenImageIO.VERSION_STRING)
    fact("resolution_preference", list(bpy.context.preferences.addons[PACKAGE].preferences.resolution))
    assert bpy.ops.illumination_lab.build_slide_scene(preset="phong-n") == {"FINISHED"}
    assert bpy.ops.illumination_lab.build_sheet() == {"FINISHED"}  # its text drawn by the wheel's OpenImageIO
    fact("outputs", outputs())
    bpy.ops.preferences.addon_disable(module=PACKAGE)
    assert PACKAGE not in bpy.context.preferences.addons
    assert not hasattr(bpy.types.Scene, "illumination_lab")
    fact("left_over", [n for n in dir(bpy.types) if "ILLUMINATION_LAB" in n.upper()])
    assert bpy.ops.extensions.package_uninstall(repo_index=index, pkg_id="illumination_lab") == {"FINISHED"}
    fact("uninstalled", not os.path.exists(os.path.join(repos[index].directory, "illumination_lab")))
    fact("add_on_folder_left", Path(repos[index].directory, "illumination_lab").exists())
print(f"{step.upper()} OK")
