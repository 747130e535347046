"""Run in a fresh bpy process by test_blend_file.py:

    python blend_reopen.py FILE.blend OUT.npz

Registers the add-on, opens the file, prints its bindings as one JSON line, renders the lab scene in
place, moves the light "Light" to MOVED_TO and renders again; both renders and their passes go to OUT.npz.
"""

import atexit
import json
import sys
from pathlib import Path

import bpy
import numpy as np

MOVED_TO = (-2.0, -3.0, 1.5)


def bindings() -> dict:
    """What binds the file's node graphs to its scene: every driver (where it writes, its expression,
    whether it is valid and a simple expression, and what it reads), the add-on's groups with their
    format and signatures, the light rigs' nodes, each material's model group and each object's modifiers."""

    def target(t):
        return [t.id.name if t.id else None, t.data_path, t.transform_type, t.transform_space]

    drivers = {}
    for kind, coll in (("group", bpy.data.node_groups), ("object", bpy.data.objects), ("material", bpy.data.materials)):
        for block in coll:
            for fc in block.animation_data.drivers if block.animation_data else ():
                d = fc.driver
                drivers.setdefault(f"{kind}:{block.name}", []).append(
                    [fc.data_path, fc.array_index, d.type, d.expression, d.is_valid, d.is_simple_expression]
                    + [[v.name, v.type, *[target(t) for t in v.targets]] for v in d.variables]
                )
    groups = {
        g.name: [g.get("il_format"), g.get("il_signature"), g.get("il_scene")]
        for g in bpy.data.node_groups
        if g.get("il_format") is not None
    }
    rigs = {
        g.name: sorted([n.name, n.node_tree.name] for n in g.nodes if n.type == "GROUP")
        for g in bpy.data.node_groups
        if g.get("il_signature") is not None
    }
    materials = {
        m.name: m.node_tree.nodes["Illumination Model"].node_tree.name
        for m in bpy.data.materials
        if m.node_tree is not None and "Illumination Model" in m.node_tree.nodes
    }
    modifiers = {
        o.name: [[m.name, m.node_group.name if m.node_group else None] for m in o.modifiers] for o in bpy.data.objects
    }
    return {
        "drivers": {k: sorted(v) for k, v in drivers.items()},
        "groups": groups,
        "rigs": rigs,
        "materials": materials,
        "modifiers": modifiers,
    }


def main(blend: Path, out: Path) -> None:
    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "samples"))
    import lab

    package = lab.load()
    package.register()
    atexit.register(package.unregister)  # bpy 4.2 crashes at exit while an add-on's classes are registered
    from illumination_lab.addon import build
    from illumination_lab.renderers.passes import render_passes

    bpy.ops.wm.open_mainfile(filepath=str(blend))
    print("BINDINGS", json.dumps(bindings()), flush=True)
    scene = bpy.data.scenes[build.LAB_SCENE]
    reopened, _ = render_passes(scene)
    bpy.data.objects["Light"].location = MOVED_TO
    moved, _ = render_passes(scene)
    np.savez(out, **{f"reopened_{k}": v for k, v in reopened.items()}, **{f"moved_{k}": v for k, v in moved.items()})


if __name__ == "__main__":
    main(Path(sys.argv[1]), Path(sys.argv[2]))
