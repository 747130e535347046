"""The extension as users get it: a validated zip with its OpenImageIO wheels that installs, enables,
works (every operator), disables and uninstalls, in a fresh Blender process."""

import json
import os
import subprocess
import sys
import sysconfig
import tomllib
import zipfile
from pathlib import Path

import pytest

from build_extension import ROOT, build, wheel_request

HERE = Path(__file__).resolve().parent
MANIFEST = tomllib.loads((ROOT / "blender_manifest.toml").read_text())
PLATFORMS = ("manylinux_2_17_x86_64", "win_amd64", "macosx_11_0_arm64", "macosx_10_15_x86_64")


@pytest.fixture(scope="module")
def package(tmp_path_factory, addon):
    return build(tmp_path_factory.mktemp("dist"))


def test_manifest_lists_the_sheets_wheels_per_platform_and_python(addon):
    wheels = [Path(w).name for w in MANIFEST["wheels"]]
    assert len(wheels) == 2 * (4 + 3)
    for python in ("cp311", "cp313"):  # Blender 4.2 to 5.0, and 5.1 on
        for package, platforms in (("openimageio-3.0.21.0", PLATFORMS), ("flip_evaluator-1.7", PLATFORMS[:3])):
            ours = [w for w in wheels if w.startswith(f"{package}-{python}-{python}-")]  # OpenImageIO < 3.1
            assert [next(p for p in PLATFORMS if p in w) for w in ours] == list(platforms)  # FLIP: no macOS x86_64
    assert MANIFEST["platforms"] == ["linux-x64", "windows-x64", "macos-arm64", "macos-x64"]
    assert MANIFEST["blender_version_min"] == "4.2.0"
    request = ["openimageio==3.0.21.0", "--python-version", "3.11", "--platform", PLATFORMS[0]]
    assert wheel_request(wheels[0])[:5] == request


def test_zip_holds_the_add_on_and_the_wheels_and_nothing_else(package):
    with zipfile.ZipFile(package) as z:
        names = z.namelist()
        manifest = tomllib.loads(z.read("blender_manifest.toml").decode())
    assert {"__init__.py", "addon/panels.py", "addon/preferences.py", "operators/render.py", "nodes/groups.py"} <= set(
        names
    )
    assert sorted(n for n in names if n.startswith("wheels/")) == sorted(
        w.removeprefix("./") for w in MANIFEST["wheels"]
    )
    assert not any(n.startswith(("tests/", "samples/", "docs/", ".")) or "__pycache__" in n for n in names)
    assert not any("numpy" in n for n in names)  # Blender's own
    assert manifest["wheels"] == MANIFEST["wheels"]
    size = package.stat().st_size
    assert 50e6 < size < 60e6  # 8 OpenImageIO wheels of 6-7 MB, 6 FLIP ones of 0.2-0.4 MB, the add-on's 0.2 MB


def roundtrip(step: str, user: Path, *args: str) -> dict:
    """Run one step of extension_roundtrip.py in a fresh process; its facts."""
    env = {**os.environ, "BLENDER_USER_RESOURCES": str(user)}
    command = [sys.executable, str(HERE / "extension_roundtrip.py"), step, *args]
    out = subprocess.run(command, capture_output=True, text=True, env=env, timeout=600)
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-3000:]
    assert f"{step.upper()} OK" in out.stdout
    lines = (line.split(" ", 2) for line in out.stdout.splitlines() if line.startswith("FACT "))
    return {key: json.loads(value) for _, key, value in lines}


def test_zip_installs_enables_runs_and_uninstalls(package, tmp_path):
    user = tmp_path / "user"
    first = roundtrip("install", user, "--", str(package))
    # Renders and sheets go to the extension's user folder, outside the installed add-on.
    assert first["output_folder"] == first["extension_user"]
    assert Path(first["output_folder"]).parts[-3:] == (".user", "user_default", "illumination_lab")
    assert len(first["panels"]) == 2
    assert first["resolution"] == [48, 24]  # the preferences' resolution
    assert first["centre_group"] == "IL Flat Model (S13)"
    assert first["fog"] == pytest.approx([9.0, 11.0], abs=1e-5)  # unit spheres at depth 10
    assert first["outputs"] == [
        f"renders/Illumination_Lab-{r}.{e}" for r in ("nodes", "reference") for e in ("exr", "json")
    ]

    python = f"python{sys.version_info.major}.{sys.version_info.minor}"
    site = user / "extensions" / ".local" / "lib" / python / "site-packages"
    assert sysconfig.get_platform() == "linux-x86_64" and (site / "OpenImageIO").is_dir()  # this platform's wheel
    again = roundtrip("restart", user)
    assert Path(again["oiio"]).parent == site / "OpenImageIO" and again["oiio_version"].startswith("3.0.21")
    assert Path(again["flip"]).parent.parent == site
    assert again["resolution_preference"] == [48, 24]
    assert {"sheets/Illumination_Lab-sheet.png", "sheets/Illumination_Lab-sheet.json"} <= set(again["outputs"])
    assert again["left_over"] == [] and again["uninstalled"] and not again["add_on_folder_left"]
