"""Shared fixtures. The add-on is loaded from this checkout as `illumination_lab` (samples/lab.py); the
tests import their helpers from tests/support/ and the scripts they also run in other processes from
tests/scripts/ (test_*.py are the only modules pytest collects).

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

TESTS = Path(__file__).resolve().parent
ROOT = TESTS.parent
sys.path[:0] = [str(ROOT / "samples"), str(TESTS), str(TESTS / "scripts")]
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
