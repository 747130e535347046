"""Arithmetic written as nodes: a small builder over one node tree, plus group interfaces and layout.

Only nodes shared by shader and geometry trees are used (Math, Vector Math, Mix), so one formula
builder serves both the per-pixel shader and the per-vertex (Gouraud) evaluation.
"""

from __future__ import annotations

import bpy

from ..core.params import Param

Value = float | tuple | bpy.types.NodeSocket
ZERO = (0.0, 0.0, 0.0)
ONE = (1.0, 1.0, 1.0)


def is_constant(value: Value, constant) -> bool:
    """True when `value` is the Python constant `constant` (sockets never are)."""
    if isinstance(value, bpy.types.NodeSocket):
        return False
    if isinstance(constant, tuple):
        return isinstance(value, tuple) and tuple(value[:3]) == constant
    return not isinstance(value, tuple) and value == constant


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
        node = self.node("ShaderNodeMath", label, operation=op, use_clamp=clamp)
        for socket, value in zip(node.inputs, (a, b, c), strict=True):
            self.feed(socket, value)
        return node.outputs[0]

    def vec(self, op: str, a: Value, b: Value = None, *, scale: Value = None, label: str = ""):
        """Vector Math; DOT_PRODUCT and LENGTH give the float output, the rest the vector."""
        node = self.node("ShaderNodeVectorMath", label, operation=op)
        self.feed(node.inputs[0], a)
        if b is not None:
            self.feed(node.inputs[1], b)
        if scale is not None:
            self.feed(node.inputs["Scale"], scale)
        return node.outputs["Value" if op in {"DOT_PRODUCT", "LENGTH", "DISTANCE"} else "Vector"]

    def mix(self, factor: Value, a: Value, b: Value, *, label: str = ""):
        """(1 - factor) a + factor b on colours, factor clamped to [0, 1]."""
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
    """An input socket described by a row of core.params."""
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


def arrange(tree: bpy.types.NodeTree, dx: float = 200.0, dy: float = 170.0) -> None:
    """Lay nodes out in columns by their distance from the inputs, so the formula reads left to right."""
    depth: dict[str, int] = {}

    def visit(node) -> int:
        if node.name not in depth:
            depth[node.name] = 0
            feeding = [link.from_node for s in node.inputs for link in s.links]
            depth[node.name] = 1 + max((visit(n) for n in feeding), default=-1)
        return depth[node.name]

    rows: dict[int, int] = {}
    for node in tree.nodes:
        col = visit(node)
        node.location = (col * dx, -rows.get(col, 0) * dy)
        rows[col] = rows.get(col, 0) + 1
