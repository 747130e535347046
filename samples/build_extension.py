"""Validate and build the extension zips with Blender's own extension tool (as `blender --command extension`).

    python samples/build_extension.py [--out dist]

Builds two zips, one per Python that Blender has used since 4.2, each with its wheels:

    illumination_lab-0.1.0.zip              Blender 4.2 to 5.0 (Python 3.11): blender_manifest.toml as it is
    illumination_lab-0.1.0-blender-5.1.zip  Blender 5.1 on (Python 3.13): the same manifest for 5.1 and cp313

First fetches the wheels each manifest lists into wheels/, each with `pip download --only-binary=:all:
--no-deps --platform P --python-version V`, skipping those already there; the file names say which
version, Python and platform each one is. Runs with the PyPI bpy (which carries the tool) or inside
Blender; prints the zips' paths.
"""

import argparse
import shutil
import subprocess
import sys
import tempfile
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MANIFEST = ROOT / "blender_manifest.toml"
# Python -> (text replacements turning the manifest into that Python's, zip name suffix).
VARIANTS = {
    "3.11": ((), ""),
    "3.13": (
        (
            ('blender_version_min = "4.2.0"', 'blender_version_min = "5.1.0"'),
            ('blender_version_max = "5.1.0"\n', ""),
            ("-cp311-cp311-", "-cp313-cp313-"),
        ),
        "-blender-5.1",
    ),
}


def manifest_text(python: str) -> str:
    """The manifest for Blender's Python `python`; each replacement must apply, so none goes stale."""
    text = MANIFEST.read_text()
    for old, new in VARIANTS[python][0]:
        if old not in text:
            raise ValueError(f"blender_manifest.toml has no {old!r} to make the Python {python} manifest from")
        text = text.replace(old, new)
    return text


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


def fetch_wheels(text: str) -> list[Path]:
    """Download every wheel the manifest `text` lists that wheels/ lacks; return the paths of all of them."""
    paths = [ROOT / w for w in tomllib.loads(text).get("wheels", [])]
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


def build_one(source: Path, out: Path, suffix: str) -> Path:
    fields = tomllib.loads((source / "blender_manifest.toml").read_text())
    zip_path = out / f"{fields['id']}-{fields['version']}{suffix}.zip"
    run_tool("validate", str(source))
    run_tool("build", "--source-dir", str(source), "--output-filepath", str(zip_path))
    return zip_path


def build(out: Path) -> dict[str, Path]:
    """Fetch the wheels, validate and build each zip into `out`; {Blender's Python: zip path}.

    Each zip is built from a copy of the add-on holding its manifest and only its wheels (the tool
    packs every file of the source folder, listed as a wheel or not).
    """
    out.mkdir(parents=True, exist_ok=True)
    zips = {}
    for python, (_, suffix) in VARIANTS.items():
        text = manifest_text(python)
        wheels = fetch_wheels(text)
        with tempfile.TemporaryDirectory(prefix="il-extension-") as tmp:
            source = Path(tmp) / ROOT.name
            skip = shutil.ignore_patterns(".*", "__pycache__", "wheels", "dist", "out", "build", "tests", "samples")
            shutil.copytree(ROOT, source, ignore=skip)
            (source / "blender_manifest.toml").write_text(text)
            (source / "wheels").mkdir()
            for wheel in wheels:
                shutil.copy2(wheel, source / "wheels" / wheel.name)
            zips[python] = build_one(source, out, suffix)
    return zips


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=ROOT / "dist", help="folder for the zips (default: dist/)")
    for python, path in build(parser.parse_args().out).items():
        print(f"{path}  (Blender with Python {python})")
