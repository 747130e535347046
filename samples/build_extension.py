"""Validate and build the extension zip with Blender's own extension tool (as `blender --command extension`).

    python samples/build_extension.py [--out dist]

First fetches the OpenImageIO wheels the manifest lists (`wheels = [...]`) into wheels/, each with
`pip download --only-binary=:all: --no-deps --platform P --python-version V`, skipping those already
there; the manifest's file names say which version, Python and platform each one is. Runs with the
PyPI bpy (which carries the tool) or inside Blender; prints the zip's path.
"""

import argparse
import subprocess
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MANIFEST = ROOT / "blender_manifest.toml"


def manifest() -> dict:
    return tomllib.loads(MANIFEST.read_text())


def blender_ext() -> Path:
    import bpy

    return Path(bpy.utils.system_resource("SCRIPTS")) / "addons_core" / "bl_pkg" / "cli" / "blender_ext.py"


def wheel_request(filename: str) -> list[str]:
    """The `pip download` arguments that fetch exactly the wheel `filename` (PEP 427 name)."""
    distribution, version, python_tag, _abi, platform = filename.removesuffix(".whl").split("-")
    python = f"{python_tag[2]}.{python_tag[3:]}"  # cp311 -> 3.11
    return [
        f"{distribution}=={version}",
        "--python-version",
        python,
        "--platform",
        platform.split(".")[0],  # manylinux_2_17_x86_64.manylinux2014_x86_64 -> the first of its tags
        "--only-binary=:all:",
        "--no-deps",
    ]


def fetch_wheels() -> list[Path]:
    """Download every wheel the manifest lists that wheels/ lacks; return the paths of all of them."""
    paths = [ROOT / w for w in manifest().get("wheels", [])]
    for path in paths:
        if not path.is_file():
            path.parent.mkdir(parents=True, exist_ok=True)
            pip = [sys.executable, "-m", "pip", "download", "--quiet", "--dest", str(path.parent)]
            subprocess.run([*pip, *wheel_request(path.name)], check=True)
        if not path.is_file():
            raise FileNotFoundError(f"pip fetched no {path.name}: the manifest's wheel name does not match PyPI's")
    return paths


def run_tool(*args: str) -> None:
    """Blender's extension tool; a failure raises with what the tool said (it reports on stdout)."""
    done = subprocess.run([sys.executable, str(blender_ext()), *args], capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"blender_ext.py {args[0]} failed:\n{done.stdout}{done.stderr}")


def build(out: Path) -> Path:
    """Fetch the wheels, validate the manifest, build the zip into `out`, and return the zip's path."""
    fetch_wheels()
    run_tool("validate", str(ROOT))
    out.mkdir(parents=True, exist_ok=True)
    run_tool("build", "--source-dir", str(ROOT), "--output-dir", str(out))
    fields = manifest()
    return out / f"{fields['id']}-{fields['version']}.zip"


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=ROOT / "dist", help="folder for the zip (default: dist/)")
    print(build(parser.parse_args().out))
