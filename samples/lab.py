"""Load this checkout as the package `illumination_lab`, the name Blender gives the installed extension;
and what the command-line scripts share besides (their arguments, the memory a render's size needs).

The sample scripts run from a clone (with the PyPI bpy or inside Blender) without installing the
extension; the add-on's own modules use relative imports only, so they work either way.
"""

import importlib.util
import os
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
    # bpy 5.3 sets OCIO to its own colour config when imported, and a child bpy that inherits it logs "Using
    # config from OCIO" on stdout (a script's output): a bpy's own config is what bpy finds without it
    ocio = Path(os.environ.get("OCIO", ""))
    if ocio.parts[-3:] == ("datafiles", "colormanagement", "config.ocio") and "bpy" in ocio.parts:
        del os.environ["OCIO"]
    return sys.modules[NAME]


def arguments() -> list[str]:
    """A sample script's own arguments: those after `--` (Blender's `blender --background --python SCRIPT --`
    keeps its own before it), else all of them."""
    return sys.argv[sys.argv.index("--") + 1 :] if "--" in sys.argv else sys.argv[1:]


# A render's peak memory a pixel (docs/conventions.md, "Memory a render needs"): 20 float32 channels of passes
# at most, held 5 times at once.
BYTES_PER_PIXEL = 5 * 20 * 4


def address_space_left() -> int | None:
    """Bytes this process may still map under its address-space limit (RLIMIT_AS), or None for no limit."""
    try:
        import resource
    except ImportError:  # Windows: no such limit
        return None
    limit = resource.getrlimit(resource.RLIMIT_AS)[0]
    if limit == resource.RLIM_INFINITY:
        return None
    try:
        status = dict(line.split(":", 1) for line in Path("/proc/self/status").read_text().splitlines())
        used = int(status["VmSize"].split()[0]) * 1024
    except (OSError, KeyError, ValueError):  # no /proc: the limit alone
        used = 0
    return limit - used


def too_big(width: int, height: int, renders: int = 1, kept: int = 0) -> str | None:
    """Why `renders` renders of width x height at once, with `kept` more images of 4 float32 channels, would
    not fit in the address space left, or None; said before any work, rather than a MemoryError after."""
    left = address_space_left()
    need = width * height * (renders * BYTES_PER_PIXEL + kept * 16)
    if left is None or need <= left:
        return None
    return (
        f"{width} x {height} needs about {need / 2**30:.1f} GiB ({BYTES_PER_PIXEL} bytes a pixel a render), "
        f"more than the {max(left, 0) / 2**30:.1f} GiB this process's address-space limit leaves"
    )
