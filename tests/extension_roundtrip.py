"""Run in a fresh bpy process by test_extension.py: install the zip, enable, use, disable, uninstall."""

import os
import sys

import bpy

zip_path = sys.argv[sys.argv.index("--") + 1]
MODULE = "bl_ext.user_default.illumination_lab"
repos = bpy.context.preferences.extensions.repos
index = next(i for i, r in enumerate(repos) if r.module == "user_default")

assert bpy.ops.extensions.package_install_files(filepath=zip_path, repo="user_default", enable_on_install=True) == {
    "FINISHED"
}
assert MODULE in bpy.context.preferences.addons
assert bpy.ops.illumination_lab.build_slide_scene(preset="phong-n") == {"FINISHED"}
scene = bpy.data.scenes["Illumination Lab"]
assert sorted(o.type for o in scene.objects) == ["CAMERA", "LIGHT", "MESH", "MESH", "MESH"]
assert "IL Local Model" in bpy.data.node_groups
bpy.ops.preferences.addon_disable(module=MODULE)
assert MODULE not in bpy.context.preferences.addons
assert not hasattr(bpy.types.Scene, "illumination_lab")
assert not hasattr(bpy.types, "ILLUMINATION_LAB_OT_build_slide_scene")
assert bpy.ops.extensions.package_uninstall(repo_index=index, pkg_id="illumination_lab") == {"FINISHED"}
assert not os.path.exists(os.path.join(repos[index].directory, "illumination_lab"))
print("ROUNDTRIP OK")
