"""Validate and build the extension zip with Blender's own extension tool (as `blender --command extension`).

    python samples/build_extension.py [--out dist]

Runs with the PyPI bpy (which carries the tool) or inside Blender; prints the zip's path.
"""

import argparse
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def blender_ext() -> Path:
    import bpy

    return Path(bpy.utils.system_resource("SCRIPTS")) / "addons_core" / "bl_pkg" / "cli" / "blender_ext.py"


def build(out: Path) -> Path:
    """Validate the manifest, build the zip into `out`, and return the zip's path."""
    tool = [sys.executable, str(blender_ext())]
    subprocess.run([*tool, "validate", str(ROOT)], check=True, capture_output=True, text=True)
    out.mkdir(parents=True, exist_ok=True)
    subprocess.run(
        [*tool, "build", "--source-dir", str(ROOT), "--output-dir", str(out)],
        check=True,
        capture_output=True,
        text=True,
    )
    manifest = (ROOT / "blender_manifest.toml").read_text()
    fields = dict(line.split(" = ", 1) for line in manifest.splitlines() if line.startswith(("id =", "version =")))
    return out / f"{fields['id'].strip(chr(34))}-{fields['version'].strip(chr(34))}.zip"


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=ROOT / "dist", help="folder for the zip (default: dist/)")
    print(build(parser.parse_args().out))
