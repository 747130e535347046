"""samples/convert.py: the closed form and the fit printed side by side, a .blend of ten mixed materials
converted headless (the PyPI bpy) into its CSV with the source byte for byte as it was, and bad input (a
hardness of 0 or 600, a material with no Principled node, a missing or unreadable file) refused in one
line, exit 2, nothing written; and Convert Material, the panel's operator, on a slide material."""

import csv
import hashlib
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

from support.users import someone_else

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "samples" / "convert.py"

# Ten mixed materials: T4's three and T5's three slides' materials (the add-on's own build), four Principled
# BSDFs, and one Emission-only material, which converts to nothing.
MAKE = """
import sys
sys.path.insert(0, {samples!r})
import lab
PACKAGE = lab.load()
import bpy
from illumination_lab.addon import build
from illumination_lab.core import presets, reflection
from illumination_lab.core.scene import Material
from illumination_lab.nodes.material import write_material
bpy.ops.wm.read_factory_settings(use_empty=True)
PACKAGE.register()
build.build_scene(presets.get("phong-n").scene((32, 16)), bpy.context.scene)
for i, m in enumerate(reflection.MODELS["phong"].presets[1].materials):
    t5 = bpy.data.materials["centre"].copy()
    t5.name = f"T5 {{i}}"
    write_material(t5, Material(**m))
for i, (r, metal, ior) in enumerate(((0.2, 0.0, 1.45), (0.5, 0.0, 1.5), (0.6, 1.0, 1.5), (0.8, 0.5, 2.0))):
    mat = bpy.data.materials.new(f"Principled {{i}}")
    if mat.node_tree is None:
        mat.use_nodes = True
    node = next(n for n in mat.node_tree.nodes if n.type == "BSDF_PRINCIPLED")
    node.inputs["Base Color"].default_value = (0.8, 0.3 + 0.1 * i, 0.2, 1.0)
    node.inputs["Roughness"].default_value = r
    node.inputs["Metallic"].default_value = metal
    node.inputs["IOR"].default_value = ior
    if "Diffuse Roughness" in node.inputs:  # Blender 4.3 on
        node.inputs["Diffuse Roughness"].default_value = 0.0
    mat.use_fake_user = True
glow = bpy.data.materials.new("Glow")
if glow.node_tree is None:
    glow.use_nodes = True
glow.node_tree.nodes.clear()
glow.node_tree.nodes.new("ShaderNodeEmission")
glow.use_fake_user = True
for m in bpy.data.materials:
    m.use_fake_user = True
bpy.ops.wm.save_as_mainfile(filepath={path!r})
PACKAGE.unregister()  # bpy 4.2 crashes at exit while an add-on's classes are registered
"""

COUNT = """
import bpy, json
bpy.ops.wm.open_mainfile(filepath={path!r})
print(json.dumps({{m.name: m.get("illumination_lab_slides") for m in bpy.data.materials}}))
"""


def run(*args, prefix=()) -> subprocess.CompletedProcess:
    command = [*prefix, sys.executable, str(SCRIPT), *map(str, args)]
    return subprocess.run(command, capture_output=True, text=True, timeout=300, cwd=ROOT)


def refused(done: subprocess.CompletedProcess, *words: str) -> str:
    assert done.returncode == 2, done.stderr
    (line,) = done.stderr.strip().splitlines()
    assert all(w in line for w in words), line
    return line


def python(code: str) -> str:
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    return done.stdout


def rmse_lines(out: str) -> list[float]:
    return [float(x) for x in re.findall(r"RMSE (\d+\.\d+)", out)]


def snapshot(folder: Path) -> dict:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


@pytest.mark.parametrize(
    "args",
    [
        ("material", "--kd", "0.4", "--ks", "0.8", "--n", "20"),
        ("material", "--ks", "0.4", "--n", "5"),
        ("hardness", "50"),
        ("to-slides", "--base", "0.8,0.45,0.2", "--metallic", "1"),
    ],
    ids=["T4 n 20", "T5 k_s 0.4", "hardness 50", "Principled to slides"],
)
def test_both_printed_the_fit_no_worse(args):
    done = run(*args)
    assert done.returncode == 0, done.stderr
    assert "closed form" in done.stdout and "fitted" in done.stdout and done.stdout.count("FLIP") == 2
    closed, fitted = rmse_lines(done.stdout)
    assert fitted <= closed


@pytest.mark.parametrize("h", ("0", "600", "ten"))
def test_a_hardness_outside_1_to_511_is_refused(tmp_path, h):
    refused(run("hardness", h), "hardness", "1-511")


@pytest.fixture(scope="module")
def blend_file():
    with tempfile.TemporaryDirectory(prefix="il-convert-") as folder:
        os.chmod(folder, 0o777)
        path = Path(folder) / "mixed.blend"
        python(MAKE.format(samples=str(ROOT / "samples"), path=str(path)))
        yield path


def sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def test_a_blend_file_converted_headless_source_untouched(blend_file, tmp_path):
    before = sha256(blend_file)
    report, saved = tmp_path / "report.csv", tmp_path / "converted.blend"
    done = run("blend", blend_file, "--csv", report, "--save-as", saved)
    assert done.returncode == 0, done.stderr
    assert sha256(blend_file) == before
    rows = list(csv.DictReader(report.open()))
    assert len(rows) == 10 and "Glow" not in {r["material"] for r in rows}
    assert sorted(r["direction"] for r in rows) == ["to principled"] * 6 + ["to slides"] * 4
    for r in rows:
        assert float(r["fitted_rmse"]) <= float(r["closed_rmse"]), r
    materials = json.loads(python(COUNT.format(path=str(saved))).strip().splitlines()[-1])
    assert {f"{r['material']} (Principled)" for r in rows if r["direction"] == "to principled"} <= set(materials)
    slides = {r["material"]: r for r in rows if r["direction"] == "to slides"}
    for name, r in slides.items():
        assert json.loads(materials[f"{name} (slides)"])["n"] == pytest.approx(json.loads(r["fitted"])["n"], rel=1e-5)


def test_without_save_as_nothing_but_the_csv(blend_file, tmp_path):
    before = snapshot(blend_file.parent)
    done = run("blend", blend_file, "--csv", tmp_path / "r.csv", "--material", "T5 0", "--material", "Principled 1")
    assert done.returncode == 0, done.stderr
    assert snapshot(blend_file.parent) == before
    assert [r["material"] for r in csv.DictReader((tmp_path / "r.csv").open())] == ["T5 0", "Principled 1"]


@pytest.mark.parametrize("case", ["no principled node", "missing", "unreadable", "save over the source"])
def test_bad_blend_input_refused_nothing_written(blend_file, case):
    with tempfile.TemporaryDirectory(prefix="il-convert-out-") as out:
        os.chmod(out, 0o777)
        out = Path(out)
        source, extra, prefix, words = blend_file, [], (), []
        if case == "no principled node":
            extra, words = ["--material", "Glow"], ["Glow", "no Principled BSDF"]
        elif case == "missing":
            source, words = out / "gone.blend", ["no readable file"]
        elif case == "unreadable":
            source = out / "locked.blend"
            shutil.copy(blend_file, source)
            os.chmod(source, 0)
            prefix, words = someone_else(), ["no readable file"]
        else:
            extra, words = ["--save-as", blend_file], ["--save-as"]
        before_source = sha256(blend_file)
        before = snapshot(out)
        refused(run("blend", source, "--csv", out / "r.csv", "--save-as", out / "new.blend", *extra, prefix=prefix)
                if case != "save over the source"
                else run("blend", source, "--csv", out / "r.csv", *extra), *words)  # fmt: skip
        assert snapshot(out) == before
        assert sha256(blend_file) == before_source


# -- the operator (in this process: the suite's bpy fixture) ---------------------------------------------


def test_convert_material_operator_adds_the_twin_and_leaves_the_source(bpy):
    from illumination_lab.addon import build
    from illumination_lab.core import convert, presets
    from illumination_lab.nodes.material import read_material

    bpy.ops.illumination_lab.build_slide_scene(preset="phong-n", width=32, height=16)
    scene = bpy.data.scenes[build.LAB_SCENE]
    obj = scene.objects["Centre"]
    before = read_material(obj.active_material).to_dict()
    with bpy.context.temp_override(scene=scene, object=obj, active_object=obj):
        assert bpy.ops.illumination_lab.convert_material() == {"FINISHED"}
    assert read_material(obj.active_material).to_dict() == before
    want = convert.to_principled(
        read_material(obj.active_material), presets.get(convert.SOURCE_PRESET).scene(convert.RESOLUTION)
    ).fitted.params
    node = next(n for n in bpy.data.materials["centre (Principled)"].node_tree.nodes if n.type == "BSDF_PRINCIPLED")
    assert node.inputs["Roughness"].default_value == pytest.approx(want["roughness"], rel=1e-6)
    assert tuple(node.inputs["Base Color"].default_value[:3]) == pytest.approx(want["base_color"], rel=1e-6)
    plain = bpy.data.objects.new("Cube", bpy.data.meshes.new("Cube"))
    plain.data.materials.append(bpy.data.materials.new("Plain"))
    if plain.active_material.node_tree is not None:  # Blender 5.0 gives a new material a Principled BSDF
        plain.active_material.node_tree.nodes.clear()
    scene.collection.objects.link(plain)
    with bpy.context.temp_override(scene=scene, object=plain, active_object=plain):
        assert not bpy.ops.illumination_lab.convert_material.poll()


def test_pairs_draws_the_preset_and_its_differences(tmp_path):
    """Each pair's figures as metrics.errors gives them on the preset's render and its swapped twin's."""
    from illumination_lab.core import metrics, presets, reference

    done = run("pairs", "--out", tmp_path / "pairs.png")
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "pairs.png").stat().st_size > 0
    desc = presets.get("phong-vs-principled").scene((576, 96))
    swapped = presets.get("phong-vs-principled").scene((576, 96))
    keys = [o.material for o in desc.objects]
    swapped.materials[keys[0]], swapped.materials[keys[1]] = desc.materials[keys[1]], desc.materials[keys[0]]
    index = reference.geometry(desc)["index"]
    e = metrics.errors(reference.render(desc), reference.render(swapped), index == 0)
    assert rmse_lines(done.stdout)[0] == pytest.approx(e["rmse"], abs=5e-5)  # printed to 4 decimals
    refused(run("pairs"), "pairs needs --out")
