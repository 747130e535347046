"""A preload that makes a Dask worker one without bpy, as a machine that has Dask but not Blender's module:
`import bpy` there raises ModuleNotFoundError (tests/test_dask.py)."""

import sys

sys.modules["bpy"] = None
