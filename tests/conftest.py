"""Shared fixtures. The add-on is loaded from this checkout as `illumination_lab` (samples/lab.py).

Blender's user folders are redirected to a temporary directory before bpy is first imported, so the
suite never touches ~/.config/blender.
"""

import atexit
import os
import shutil
import sys
import tempfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "samples"))
if "BLENDER_USER_RESOURCES" not in os.environ:  # made here, so removed here when the session ends
    os.environ["BLENDER_USER_RESOURCES"] = tempfile.mkdtemp(prefix="il-blender-user-")
    atexit.register(shutil.rmtree, os.environ["BLENDER_USER_RESOURCES"], ignore_errors=True)

import lab  # noqa: E402

lab.load()


@pytest.fixture(scope="session")
def addon():
    """bpy with the add-on registered (once per session)."""
    import bpy

    package = sys.modules[lab.NAME]
    package.register()
    yield bpy
    package.unregister()


@pytest.fixture
def bpy(addon):
    """An empty Blender file for each test, the add-on registered."""
    addon.ops.wm.read_factory_settings(use_empty=True)
    yield addon
    addon.ops.wm.read_factory_settings(use_empty=True)
