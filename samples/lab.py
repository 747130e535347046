"""Load this checkout as the package `illumination_lab`, the name Blender gives the installed extension.

The sample scripts run from a clone (with the PyPI bpy or inside Blender) without installing the
extension; the add-on's own modules use relative imports only, so they work either way.
"""

import importlib.util
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
NAME = "illumination_lab"


def load():
    """The add-on package, imported from ROOT (once per process)."""
    if NAME not in sys.modules:
        spec = importlib.util.spec_from_file_location(
            NAME, ROOT / "__init__.py", submodule_search_locations=[str(ROOT)]
        )
        module = importlib.util.module_from_spec(spec)
        sys.modules[NAME] = module
        spec.loader.exec_module(module)
    return sys.modules[NAME]


def arguments() -> list[str]:
    """A sample script's own arguments: those after `--` (Blender's `blender --background --python SCRIPT --`
    keeps its own before it), else all of them."""
    return sys.argv[sys.argv.index("--") + 1 :] if "--" in sys.argv else sys.argv[1:]
