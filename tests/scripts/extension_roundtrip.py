"""Run in fresh bpy processes by test_extension.py, sharing one BLENDER_USER_RESOURCES:

    python extension_roundtrip.py install -- ZIP   install and enable the zip, run every operator
    python extension_roundtrip.py restart          the next session: its wheels first on sys.path; enable it,
                                                   build a sheet with them, then disable and uninstall
    python extension_roundtrip.py refuse -- ZIP    a zip for another Blender: refused, nothing installed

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


if step == "refuse":
    try:
        result = bpy.ops.extensions.package_install_files(
            filepath=sys.argv[sys.argv.index("--") + 1], repo="user_default"
        )
        fact("refused", sorted(result))
    except RuntimeError as err:
        fact("refused", str(err))
    fact("installed", os.path.exists(os.path.join(repos[index].directory, "illumination_lab")))
elif step == "install":
    zip_path = sys.argv[sys.argv.index("--") + 1]
    installed = bpy.ops.extensions.package_install_files(filepath=zip_path, repo="user_default", enable_on_install=True)
    assert installed == {"FINISHED"} and PACKAGE in bpy.context.preferences.addons
    prefs = bpy.context.preferences.addons[PACKAGE].preferences
    prefs.resolution, prefs.samples = (48, 24), 1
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
    # Blender enables it at startup from the saved preferences; the bpy module starts from factory
    # settings, and bpy 4.2's wm.read_userpref crashes, so enable it as the preferences would.
    bpy.ops.preferences.addon_enable(module=PACKAGE)
    import flip_evaluator
    import OpenImageIO

    fact("oiio", OpenImageIO.__file__)
    fact("flip", flip_evaluator.__file__)
    fact("oiio_version", OpenImageIO.VERSION_STRING)
    prefs = bpy.context.preferences.addons[PACKAGE].preferences
    prefs.resolution, prefs.samples = (48, 24), 1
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
