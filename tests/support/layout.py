"""A recording stand-in for bpy.types.UILayout, and the contexts panels meet, for testing draw() headless.

There is no Blender window here, so panels cannot draw into a real layout. `Layout` records each
prop / operator / label / menu call instead and returns itself (a child sharing the record) for the
sub-layouts. It checks what Blender would: a prop names an existing RNA property of its data, an
operator exists, and an operator button only sets properties the operator has.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from types import SimpleNamespace

import bpy


@dataclass
class Call:
    kind: str  # prop, operator, label, menu, operator_menu_enum, separator
    data: object = None  # prop: the struct; operator / menu: the idname
    name: str = ""  # prop: the property; operator_menu_enum: the enum property
    options: dict = field(default_factory=dict)  # text, icon, depress, expand, ...
    properties: dict = field(default_factory=dict)  # operator: what the button sets
    state: dict = field(default_factory=dict)  # the layout's active / enabled when the call was made


class OperatorButton:
    """What layout.operator returns: assigning a property records it, as OperatorProperties would."""

    def __init__(self, idname: str, record: dict):
        rna = operator_rna(idname)
        object.__setattr__(self, "_rna", rna)
        object.__setattr__(self, "_record", record)

    def __setattr__(self, name, value):
        if name not in self._rna.properties:
            raise AttributeError(f"operator {self._rna.identifier} has no property {name!r}")
        self._record[name] = value


def operator_rna(idname: str):
    module, name = idname.split(".")
    return getattr(getattr(bpy.ops, module), name).get_rna_type()


class Layout:
    def __init__(self, calls: list[Call] | None = None):
        self.calls = [] if calls is None else calls
        self.active = self.enabled = True
        self.alert = self.use_property_split = self.use_property_decorate = False

    def _add(self, call: Call) -> Call:
        call.state = {"active": self.active, "enabled": self.enabled}
        self.calls.append(call)
        return call

    def _child(self, *args, **kwargs) -> Layout:
        child = Layout(self.calls)
        child.active, child.enabled = self.active, self.enabled
        return child

    row = column = box = split = grid_flow = column_flow = _child

    def prop(self, data, property, **options):
        if property not in data.bl_rna.properties:
            raise AttributeError(f"{data!r} has no property {property!r}")
        self._add(Call("prop", data, property, options))

    def operator(self, idname, **options):
        call = self._add(Call("operator", idname, options=options))
        return OperatorButton(idname, call.properties)

    def operator_menu_enum(self, idname, property, **options):
        if property not in operator_rna(idname).properties:
            raise AttributeError(f"operator {idname} has no property {property!r}")
        self._add(Call("operator_menu_enum", idname, property, options))

    def menu(self, idname, **options):
        if not hasattr(bpy.types, idname):
            raise AttributeError(f"no menu {idname!r} is registered")
        self._add(Call("menu", idname, options=options))

    def label(self, **options):
        self._add(Call("label", options=options))

    def separator(self, **options):
        self._add(Call("separator", options=options))

    # -- what the tests read back ---------------------------------------------------------------------

    def of(self, kind: str) -> list[Call]:
        return [c for c in self.calls if c.kind == kind]

    def props(self) -> list[tuple[str, str]]:
        """(owner, property) of every prop call; a socket's owner is its name, a struct's its RNA type."""
        return [
            (c.data.name if isinstance(c.data, bpy.types.NodeSocket) else c.data.bl_rna.identifier, c.name)
            for c in self.of("prop")
        ]

    def operators(self) -> list[tuple[str, dict]]:
        return [(c.data, c.properties) for c in self.of("operator")]

    def labels(self) -> list[str]:
        return [c.options.get("text", "") for c in self.of("label")]


class Drawing:
    """`self` for a draw method: the recording layout, and the struct's own attributes (AddonPreferences)."""

    def __init__(self, layout: Layout, data=None):
        self.layout, self._data = layout, data

    def __getattr__(self, name):
        return getattr(self._data, name)


def draw(cls, context, method: str = "draw", data=None) -> Layout:
    """Run a Panel's, Menu's or AddonPreferences' draw (or draw_header) into a fresh recording layout."""
    layout = Layout()
    getattr(cls, method)(Drawing(layout, data), context)
    return layout


def context(scene, obj=None, material_tab: bool = False, **extra) -> SimpleNamespace:
    """What a panel reads from bpy.context; the Properties editor's material tab also gives `material`."""
    ctx = SimpleNamespace(
        scene=scene,
        object=obj,
        view_layer=scene.view_layers[0],
        window=None,
        window_manager=bpy.context.window_manager,
        preferences=bpy.context.preferences,
        **extra,
    )
    if material_tab:
        ctx.material = obj.active_material if obj is not None else None
    return ctx
