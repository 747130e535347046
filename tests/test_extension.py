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

from build_extension import ROOT, build, manifest_text, wheel_request

ROUNDTRIP = Path(__file__).resolve().parent / "scripts" / "extension_roundtrip.py"
MANIFEST = tomllib.loads((ROOT / "blender_manifest.toml").read_text())
PLATFORMS = ("manylinux_2_17_x86_64", "win_amd64", "macosx_11_0_arm64", "macosx_10_15_x86_64")
PYTHON = f"{sys.version_info.major}.{sys.version_info.minor}"  # this Blender's: 3.11 up to 5.0, 3.13 from 5.1


@pytest.fixture(scope="module")
def zips(tmp_path_factory, addon):
    return build(tmp_path_factory.mktemp("dist"))


@pytest.mark.parametrize(
    ("python", "tag", "lowest", "highest"), [("3.11", "cp311", "4.2.0", "5.1.0"), ("3.13", "cp313", "5.1.0", None)]
)
def test_each_zip_is_for_one_blender_python_with_the_sheets_wheels_per_platform(addon, python, tag, lowest, highest):
    manifest = tomllib.loads(manifest_text(python))
    assert (manifest["blender_version_min"], manifest.get("blender_version_max")) == (lowest, highest)
    wheels = [Path(w).name for w in manifest["wheels"]]
    assert len(wheels) == 4 + 3 and all(f"-{tag}-{tag}-" in w for w in wheels)
    for package, platforms in (("openimageio-3.0.21.0", PLATFORMS), ("flip_evaluator-1.7", PLATFORMS[:3])):
        ours = [w for w in wheels if w.startswith(f"{package}-")]  # OpenImageIO < 3.1
        assert [next(p for p in PLATFORMS if p in w) for w in ours] == list(platforms)  # FLIP: no macOS x86_64
    assert manifest["platforms"] == ["linux-x64", "windows-x64", "macos-arm64", "macos-x64"]
    request = ["openimageio==3.0.21.0", "--python-version", python, "--platform", PLATFORMS[0]]
    assert wheel_request(wheels[0])[:5] == request
    assert tomllib.loads(manifest_text("3.11")) == MANIFEST  # the committed manifest is the 4.2 to 5.0 one


def test_zips_hold_the_add_on_and_their_wheels_and_nothing_else(zips):
    assert sorted(zips) == ["3.11", "3.13"]
    assert [p.name for p in zips.values()] == ["illumination_lab-0.1.0.zip", "illumination_lab-0.1.0-blender-5.1.zip"]
    for python, path in zips.items():
        with zipfile.ZipFile(path) as z:
            names = z.namelist()
            manifest = tomllib.loads(z.read("blender_manifest.toml").decode())
        wanted = {"__init__.py", "ui/panels.py", "addon/preferences.py", "operators/render_view.py", "nodes/trees.py"}
        assert wanted <= set(names)
        wheels = tomllib.loads(manifest_text(python))["wheels"]
        assert sorted(n for n in names if n.startswith("wheels/")) == sorted(w.removeprefix("./") for w in wheels)
        assert not any(n.startswith(("tests/", "samples/", "docs/", ".")) or "__pycache__" in n for n in names)
        assert not any("numpy" in n for n in names)  # Blender's own
        assert manifest["wheels"] == wheels
        size = path.stat().st_size
        assert 26e6 < size < 29e6  # 4 OpenImageIO wheels of 6-7 MB, 3 FLIP ones of 0.2-0.4 MB, the add-on's 0.2 MB


def roundtrip(step: str, user: Path, *args: str) -> dict:
    """Run one step of tests/scripts/extension_roundtrip.py in a fresh process; its facts."""
    env = {**os.environ, "BLENDER_USER_RESOURCES": str(user)}
    command = [sys.executable, str(ROUNDTRIP), step, *args]
    out = subprocess.run(command, capture_output=True, text=True, env=env, timeout=600)
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-3000:]
    assert f"{step.upper()} OK" in out.stdout
    lines = (line.split(" ", 2) for line in out.stdout.splitlines() if line.startswith("FACT "))
    return {key: json.loads(value) for _, key, value in lines} | {"log": out.stdout + out.stderr}


def test_zip_installs_enables_runs_and_uninstalls(zips, tmp_path):
    user = tmp_path / "user"
    other = next(path for python, path in zips.items() if python != PYTHON)
    refused = roundtrip("refuse", user, "--", str(other))
    assert (
        not refused["installed"] and "version (5.1.0)" in refused["log"]
    )  # below the minimum, or not below the maximum
    first = roundtrip("install", user, "--", str(zips[PYTHON]))
    # Renders and sheets go to the extension's user folder, outside the installed add-on.
    assert first["output_folder"] == first["extension_user"]
    assert Path(first["output_folder"]).parts[-3:] == (".user", "user_default", "illumination_lab")
    assert first["panels"] == [
        "IMAGE_PT_illumination_lab",
        "MATERIAL_PT_illumination_lab",
        "VIEW3D_PT_illumination_lab",
    ]
    assert first["resolution"] == [48, 24]  # the preferences' resolution
    assert first["centre_group"] == "IL Flat Shading (S13)"
    assert first["fog"] == pytest.approx([9.0, 11.0], abs=1e-5)  # unit spheres at depth 10
    renders = [f"renders/Illumination_Lab-{r}.{e}" for r in ("nodes", "reference") for e in ("exr", "json")]
    assert first["outputs"] == renders

    site = user / "extensions" / ".local" / "lib" / f"python{PYTHON}" / "site-packages"
    assert sysconfig.get_platform() == "linux-x86_64"
    extension = next(site.glob("OpenImageIO/OpenImageIO.*.so")).name  # this platform's wheel, for this Python
    assert extension.startswith(f"OpenImageIO.cpython-{PYTHON.replace('.', '')}-x86_64-linux-gnu")
    assert (site / "flip_evaluator").is_dir()
    again = roundtrip("restart", user)
    assert Path(again["oiio"]).parent == site / "OpenImageIO" and again["oiio_version"].startswith("3.0.21")
    assert Path(again["flip"]).parent.parent == site
    assert {"sheets/Illumination_Lab-sheet.png", "sheets/Illumination_Lab-sheet.json"} <= set(again["outputs"])
    assert again["left_over"] == [] and again["uninstalled"] and not again["add_on_folder_left"]
