"""The extension as users get it: a validated zip that installs, enables, works, disables and uninstalls."""

import os
import subprocess
import sys
import zipfile
from pathlib import Path

from build_extension import build

HERE = Path(__file__).resolve().parent


def test_zip_installs_enables_runs_and_uninstalls(tmp_path, addon):
    zip_path = build(tmp_path / "dist")
    names = zipfile.ZipFile(zip_path).namelist()
    assert "blender_manifest.toml" in names and "__init__.py" in names and "nodes/groups.py" in names
    assert not any(n.startswith(("tests/", "samples/", ".")) for n in names)
    env = {**os.environ, "BLENDER_USER_RESOURCES": str(tmp_path / "user")}
    out = subprocess.run(
        [sys.executable, str(HERE / "extension_roundtrip.py"), "--", str(zip_path)],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
    )
    assert out.returncode == 0, out.stderr[-2000:]
    assert "ROUNDTRIP OK" in out.stdout
