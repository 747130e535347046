"""Arithmetic written as nodes: a small builder over one node tree, plus group interfaces and layout.

Only nodes shared by shader and geometry trees are used (Math, Vector Math, Mix), so one formula
builder serves both the per-pixel shader and the per-vertex (Gouraud) evaluation.
"""

from __future__ import annotations

import bpy

from ..core.fold import MATH, ONE, VECTOR, ZERO, is_constant, is_number, is_vector
from ..core.parameters import Param

Value = float | tuple | bpy.types.NodeSocket  # an operand: a constant (folds, core/fold.py) or a socket


class Graph:
    """Adds nodes to `tree`; every operand may be a socket (linked) or a constant (set)."""

    def __init__(self, tree: bpy.types.NodeTree):
        self.tree = tree

    def node(self, idname: str, label: str = "", **attrs) -> bpy.types.Node:
        node = self.tree.nodes.new(idname)
        for key, value in attrs.items():
            setattr(node, key, value)
        node.label = label
        return node

    def feed(self, socket: bpy.types.NodeSocket, value: Value) -> None:
        if isinstance(value, bpy.types.NodeSocket):
            self.tree.links.new(value, socket)
        elif socket.type == "RGBA" and isinstance(value, tuple) and len(value) == 3:
            socket.default_value = (*value, 1.0)
        else:
            socket.default_value = value

    def math(self, op: str, a: Value, b: Value = 0.0, c: Value = 0.0, *, clamp: bool = False, label: str = ""):
        if op in MATH and all(is_number(x) for x in (a, b, c)):  # fold, with the node's own rules
            value = MATH[op](float(a), float(b), float(c))
            return min(max(value, 0.0), 1.0) if clamp else value
        node = self.node("ShaderNodeMath", label, operation=op, use_clamp=clamp)
        for socket, value in zip(node.inputs, (a, b, c), strict=True):
            self.feed(socket, value)
        return node.outputs[0]

    def vec(self, op: str, a: Value, b: Value = None, *, scale: Value = None, label: str = ""):
        """Vector Math; DOT_PRODUCT and LENGTH give the float output, the rest the vector."""
        if op in VECTOR and is_vector(a) and (b is None or is_vector(b)) and (scale is None or is_number(scale)):
            return VECTOR[op](tuple(a[:3]), tuple(b[:3]) if b is not None else ZERO, 1.0 if scale is None else scale)
        node = self.node("ShaderNodeVectorMath", label, operation=op)
        self.feed(node.inputs[0], a)
        if b is not None:
            self.feed(node.inputs[1], b)
        if scale is not None:
            self.feed(node.inputs["Scale"], scale)
        return node.outputs["Value" if op in {"DOT_PRODUCT", "LENGTH", "DISTANCE"} else "Vector"]

    def mix(self, factor: Value, a: Value, b: Value, *, label: str = ""):
        """(1 - factor) a + factor b on colours, factor clamped to [0, 1]."""
        if is_constant(factor, 0.0):
            return a
        if is_constant(factor, 1.0):
            return b
        node = self.node("ShaderNodeMix", label, data_type="RGBA", blend_type="MIX", clamp_factor=True)
        sockets = {s.identifier: s for s in node.inputs}
        self.feed(sockets["Factor_Float"], factor)
        self.feed(sockets["A_Color"], a)
        self.feed(sockets["B_Color"], b)
        return next(s for s in node.outputs if s.identifier == "Result_Color")

    # -- arithmetic that folds constants, so switched-off terms emit no nodes ----------------------

    def add(self, a: Value, b: Value, label: str = ""):
        if is_constant(a, 0.0):
            return b
        if is_constant(b, 0.0):
            return a
        return self.math("ADD", a, b, label=label)

    def mul(self, a: Value, b: Value, label: str = ""):
        if is_constant(a, 0.0) or is_constant(b, 0.0):
            return 0.0
        if is_constant(a, 1.0):
            return b
        if is_constant(b, 1.0):
            return a
        return self.math("MULTIPLY", a, b, label=label)

    def vadd(self, a: Value, b: Value, label: str = ""):
        if is_constant(a, ZERO):
            return b
        if is_constant(b, ZERO):
            return a
        return self.vec("ADD", a, b, label=label)

    def vmul(self, a: Value, b: Value, label: str = ""):
        """Component-wise product (colour times colour)."""
        if is_constant(a, ZERO) or is_constant(b, ZERO):
            return ZERO
        if is_constant(a, ONE):
            return b
        if is_constant(b, ONE):
            return a
        return self.vec("MULTIPLY", a, b, label=label)

    def scale(self, v: Value, s: Value, label: str = ""):
        if is_constant(v, ZERO) or is_constant(s, 0.0):
            return ZERO
        if is_constant(s, 1.0):
            return v
        return self.vec("SCALE", v, scale=s, label=label)

    def after(self, value: Value, earlier: Value):
        """`value` unchanged, but computed only once `earlier` is: Cycles' SVM compiler emits every node
        whose inputs are ready in one sweep, so many independent lights would all hold their results on
        its 255-float stack at once ("out of SVM stack space"); this zero depends on the earlier result
        (min(x, -3e38) is -3e38 for any finite x, and max(that, 0) is 0) and makes them wait in turn."""
        x = self.node("ShaderNodeSeparateXYZ", "after")
        self.feed(x.inputs[0], earlier)
        zero = self.math("MAXIMUM", self.math("MINIMUM", x.outputs[0], -3.0e38), 0.0, label="0, after")
        return self.vec("ADD", value, self.vec("SCALE", ONE, scale=zero), label="in turn")

    def shared(self, name: str, inputs: dict[str, str], outputs: dict[str, str], build, **values: Value) -> dict:
        """A group `inputs` -> `outputs` ({socket name: kind}) built once per file under `name` ("(GN)"
        added in a geometry tree) by build(graph, {input: socket}) -> {output: operand}, instanced here with
        its inputs fed from `values`; returns its outputs by name. For node arithmetic too large to repeat
        in every group that reads it (the Principled BSDF's tables): a tree of thousands of nodes takes
        Blender minutes to build, the same nodes in small groups seconds."""
        full = name + ("" if self.tree.bl_idname == "ShaderNodeTree" else " (GN)")
        tree = bpy.data.node_groups.get(full)
        if tree is None:
            tree = bpy.data.node_groups.new("IL building", self.tree.bl_idname)
            try:
                for socket, kind in inputs.items():
                    add_socket(tree, socket, kind)
                for socket, kind in outputs.items():
                    add_socket(tree, socket, kind, output=True)
                sub = Graph(tree)
                gin, gout = sub.node("NodeGroupInput"), sub.node("NodeGroupOutput")
                result = build(sub, {socket: gin.outputs[socket] for socket in inputs})
                for socket in outputs:
                    sub.feed(gout.inputs[socket], result[socket])
            except BaseException:
                bpy.data.node_groups.remove(tree)
                raise
            arrange(tree)
            tree.name = full
        node = self.group(tree, name, **values)
        return {socket: node.outputs[socket] for socket in outputs}

    def group(self, tree: bpy.types.NodeTree, label: str = "", **inputs: Value) -> bpy.types.Node:
        node = self.node("ShaderNodeGroup" if self.tree.bl_idname == "ShaderNodeTree" else "GeometryNodeGroup", label)
        node.node_tree = tree
        for name, value in inputs.items():
            self.feed(node.inputs[name], value)
        return node


SOCKET_TYPES = {
    "float": "NodeSocketFloat",
    "color": "NodeSocketColor",
    "vector": "NodeSocketVector",
    "geometry": "NodeSocketGeometry",
    "object": "NodeSocketObject",
}


def add_socket(
    tree: bpy.types.NodeTree,
    name: str,
    kind: str,
    *,
    output: bool = False,
    description: str = "",
    default=None,
    lo: float | None = None,
    hi: float | None = None,
    subtype: str = "",
):
    """One interface socket with its description, default, range and subtype."""
    sock = tree.interface.new_socket(name, in_out="OUTPUT" if output else "INPUT", socket_type=SOCKET_TYPES[kind])
    sock.description = description
    if subtype:
        sock.subtype = subtype
    if default is not None:
        sock.default_value = (*default, 1.0) if kind == "color" else default
    if lo is not None:
        sock.min_value, sock.max_value = lo, hi
    return sock


def add_param_socket(tree: bpy.types.NodeTree, p: Param):
    """An input socket described by a row of core.parameters."""
    if p.subtype == "COLOR":
        return add_socket(tree, p.label, "color", description=p.description, default=p.default)
    return add_socket(
        tree,
        p.label,
        "float",
        description=p.description,
        default=p.default,
        lo=p.min,
        hi=p.max,
        subtype="" if p.subtype == "NONE" else p.subtype,
    )


def group_io(tree: bpy.types.NodeTree) -> tuple[bpy.types.Node, bpy.types.Node]:
    """A group's Group Input and Group Output nodes, new."""
    g = Graph(tree)
    return g.node("NodeGroupInput"), g.node("NodeGroupOutput")


def arrange(tree: bpy.types.NodeTree, dx: float = 200.0, dy: float = 170.0) -> None:
    """Lay nodes out in columns by their distance from the inputs, so the formula reads left to right."""
    feeding: dict[str, list[str]] = {}
    for link in tree.links:  # one pass: a socket's own .links scans every link of the tree
        feeding.setdefault(link.to_node.name, []).append(link.from_node.name)
    depth: dict[str, int] = {}
    remaining = {node.name for node in tree.nodes}
    while remaining:  # in waves, not recursion: chains of lights run hundreds of nodes deep
        wave = [n for n in remaining if all(f in depth for f in feeding.get(n, ()))] or sorted(remaining)
        for name in wave:
            depth[name] = 1 + max((depth.get(f, 0) for f in feeding.get(name, ())), default=-1)
        remaining.difference_update(wave)
    rows: dict[int, int] = {}
    for node in tree.nodes:
        col = depth[node.name]
        node.location = (col * dx, -rows.get(col, 0) * dy)
        rows[col] = rows.get(col, 0) + 1


def new_material(name: str) -> bpy.types.Material:
    """A new material with an empty node tree, for a graph to fill."""
    mat = bpy.data.materials.new(name)
    if mat.node_tree is None:  # Blender < 5.0 creates the tree only on request
        mat.use_nodes = True
    mat.node_tree.nodes.clear()
    return mat
