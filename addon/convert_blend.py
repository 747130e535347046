"""The Blender side of material conversion (core/convert.py): a material read as a conversion's source,
its twin written as a new material, and every material of the open file converted into CSV rows.

A slides' material (its "Illumination Model" group node) converts to the Principled BSDF; a material
whose surface holds a Principled BSDF converts to the slides' Phong. The twins are new materials beside
the sources, which stay as they were: a Principled twin a Principled BSDF node tree, a slides' twin the
fitted values as the custom property "illumination_lab_slides" (a slides' material proper needs a lab
scene's light rig: Build Scene makes one).
"""

from __future__ import annotations

import json

import bpy

from ..core import convert, presets
from ..core.scene import Material
from ..nodes.material import illumination_node, models_of, read_material

PRINCIPLED = "BSDF_PRINCIPLED"
DIFFUSE = "Diffuse Roughness"  # Blender 4.3 on; 4.2's Principled has none, its diffuse layer Lambert (roughness 0)
NOTHING = "has no Principled BSDF, nor an Illumination Model node whose specular model has a width"
COLUMNS = (
    "material",
    "direction",
    "source",
    "closed",
    "closed_max",
    "closed_rmse",
    "closed_flip",
    "fitted",
    "fitted_max",
    "fitted_rmse",
    "fitted_flip",
)


def principled_node(mat: bpy.types.Material | None) -> bpy.types.Node | None:
    if mat is None or mat.node_tree is None:
        return None
    return next((n for n in mat.node_tree.nodes if n.type == PRINCIPLED), None)


def read_principled(node: bpy.types.Node) -> Material:
    """The Principled BSDF node's lobe-shaping inputs as a material of the `principled` model (k_d = 0, its
    Base Color k_s O_s and O_d; no ambient): what core/reflection/principled.py covers of it."""
    inputs = node.inputs
    base = tuple(float(c) for c in inputs["Base Color"].default_value[:3])
    tint = sum(inputs["Specular Tint"].default_value[:3]) / 3.0
    return Material(
        ka=0.0,
        kd=0.0,
        ks=1.0,
        Od=base,
        Os=base,
        specular=convert.PRINCIPLED if node.distribution == "MULTI_GGX" else convert.PRINCIPLED_GGX,
        metallic=float(inputs["Metallic"].default_value),
        roughness=float(inputs["Roughness"].default_value),
        eta=min(max(float(inputs["IOR"].default_value), 1.0), convert.IOR_MAX),
        specular_ior_level=min(float(inputs["Specular IOR Level"].default_value), 1.0),
        specular_tint=tint,
        diffuse_roughness=float(inputs[DIFFUSE].default_value) if DIFFUSE in inputs else 0.0,
    )


def convertible(mat: bpy.types.Material) -> str | None:
    """What a material converts to: "to principled" (a slides' material whose specular model has a width,
    convert.sources`), "to slides" (a Principled BSDF) or None."""
    node = illumination_node(mat)
    if node is not None:
        return "to principled" if models_of(node)[1] in convert.sources() else None
    return "to slides" if principled_node(mat) is not None else None


def convert_material(mat: bpy.types.Material) -> convert.Conversion:
    direction = convertible(mat)
    if direction is None:
        raise ValueError(f"material {mat.name!r} {NOTHING}")
    scene = presets.get(convert.SOURCE_PRESET).scene(convert.RESOLUTION)
    if direction == "to principled":
        return convert.to_principled(read_material(mat), scene)
    return convert.to_slides(read_principled(principled_node(mat)), scene)


def write_twin(mat: bpy.types.Material, result: convert.Result) -> bpy.types.Material:
    """The twin as a new material named after its source, kept by a fake user (no object uses it yet)."""
    p = result.params
    if "base_color" in p:
        twin = bpy.data.materials.new(f"{mat.name} (Principled)")
        if twin.node_tree is None:  # Blender < 5.0 makes the default tree only on request
            twin.use_nodes = True
        node = principled_node(twin)
        node.inputs["Base Color"].default_value = (*p["base_color"], 1.0)
        node.inputs["Roughness"].default_value = p["roughness"]
        node.inputs["IOR"].default_value = p["eta"]
        node.inputs["Metallic"].default_value = p["metallic"]
        node.inputs["Specular IOR Level"].default_value = convert.TWIN["specular_ior_level"]
        if DIFFUSE in node.inputs:
            node.inputs[DIFFUSE].default_value = convert.TWIN["diffuse_roughness"]
        twin.use_fake_user = True
        return twin
    twin = bpy.data.materials.new(f"{mat.name} (slides)")
    twin["illumination_lab_slides"] = json.dumps({"ka": result.material.ka, **p})
    twin.diffuse_color = (*(p["kd"] * c for c in p["Od"]), 1.0)
    twin.use_fake_user = True
    return twin


def _text(d: dict) -> str:
    return json.dumps({k: [round(x, 6) for x in v] if isinstance(v, tuple) else round(v, 6) for k, v in d.items()})


def row(mat: bpy.types.Material, c: convert.Conversion) -> dict:
    out = {"material": mat.name, "direction": convertible(mat), "source": _text(c.source)}
    for name, r in (("closed", c.closed), ("fitted", c.fitted)):
        out |= {name: _text(r.params), f"{name}_max": r.max_abs, f"{name}_rmse": r.rmse, f"{name}_flip": r.flip}
    return out


def convert_file(names: list[str] | None = None, twins: bool = False) -> list[dict]:
    """Rows for the named materials of the open file (default: every convertible one); with `twins`, each
    twin added as a new material. ValueError for a named material that does not convert, or none at all."""
    if names:
        missing = [n for n in names if n not in bpy.data.materials]
        if missing:
            raise ValueError(f"no material named {', '.join(map(repr, missing))} in the file")
        chosen = [bpy.data.materials[n] for n in names]
        for mat in chosen:
            if convertible(mat) is None:
                raise ValueError(f"material {mat.name!r} {NOTHING}")
    else:
        chosen = [m for m in bpy.data.materials if convertible(m) is not None]
        if not chosen:
            raise ValueError("the file holds no material to convert: every one " + NOTHING)
    rows, results = [], []
    for mat in chosen:
        c = convert_material(mat)
        rows.append(row(mat, c))
        results.append((mat, c))
    if twins:  # only after every conversion succeeded: no half-converted file
        for mat, c in results:
            write_twin(mat, c.fitted)
    return rows
