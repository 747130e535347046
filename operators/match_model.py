"""Match With Model: give the active slide material another specular model, at the width and k_s that fit its
present lobe best (core/fitting.py: least squares on the lobes), and open the sheet of what is left.

The sheet renders the camera view with the numpy reference before and after, their difference as the
sheets' heat map with its figures, and a row with the two lobes at the material's highlight; its footer
gives the fit's residual beside the closed-form map's. A k_s the fit would take past 1 is held at 1, and
the report says so.
"""

from __future__ import annotations

import bpy

from ..core import fitting, lobes, metrics, reflection
from ..core.scene import SceneError
from ..nodes.material import read_material, write_material
from ..renderers.registry import RENDERERS
from ..sheets import layout, plans
from .polls import NeedsSlideMaterial, active_material
from .sheet import save_sheet
from .view import description

RENDERER = "reference"


def width_models() -> list[str]:
    """The specular models a material can be matched with: those with a width to fit."""
    return list(reflection.widths())


class ILLUMINATION_LAB_OT_match_model(NeedsSlideMaterial, bpy.types.Operator):
    """Give the active material another specular model at the width and k_s that fit its lobe best, and open the
    sheet of the residual"""

    bl_idname = "illumination_lab.match_model"
    bl_label = "Match With Model"
    bl_options = {"REGISTER", "UNDO"}

    model: bpy.props.StringProperty(name="Model", description="The specular model to match with")

    @classmethod
    def description(cls, context, properties):
        return f"Match this material's lobe with {properties.model}" if properties.model else cls.__doc__

    def execute(self, context):
        scene, mat = context.scene, active_material(context)
        widths = reflection.widths()
        if self.model not in widths:
            self.report({"ERROR"}, f"{self.model!r} has no width to fit; one of {', '.join(widths)}")
            return {"CANCELLED"}
        m = read_material(mat)
        if m.ks <= 0.0 or m.specular not in widths:
            self.report({"ERROR"}, f"{mat.name}: no specular lobe to match (k_s = {m.ks:g}, {m.specular})")
            return {"CANCELLED"}
        try:
            source = lobes.Lobe(m.specular, dict(m.params), m.ks)
            samples = fitting.Samples()
            fit, closed = fitting.fit(source, self.model, samples), fitting.closed(source, self.model, samples)
            before_desc = description(scene)
            before = RENDERERS[RENDERER].run(before_desc)
            bpy.ops.illumination_lab.set_reflection_model(term="specular", model=self.model)
            new = read_material(mat)
            new.params.update(fit.params)
            ks = fit.scale  # the source lobe carries its k_s: s is the target's k_s itself
            new.ks = min(ks, 1.0)
            write_material(mat, new)
            after_desc = description(scene)
            after = RENDERERS[RENDERER].run(after_desc)
            paths = self.sheet(context, mat.name, source, fit, closed, ks, before_desc, before, after)
        except (SceneError, ValueError, OSError) as err:
            self.report({"ERROR"}, f"Match: {err}")
            return {"CANCELLED"}
        held = f", k_s held at 1 (the fit asks {ks:.3g})" if ks > 1.0 else ""
        self.report(
            {"INFO"},
            f"{mat.name}: {self.model} {widths[self.model].param} = {fit.width:.4g}, k_s = {new.ks:.4g}{held}; "
            f"residual {fit.residual:.4f} (closed form {closed.residual:.4f}) -> {paths['png']}",
        )
        return {"FINISHED"}

    def sheet(self, context, name, source, fit, closed, ks, desc, before, after):
        """Before, after, |before - after| with its figures, and the two lobes at the material's highlight."""
        figures = metrics.compare(before.rgba, after.rgba)
        key, target = (reflection.widths()[model].param for model in (source.model, fit.model))
        was = f"{source.model} {key} = {source.params[key]:.4g}"
        now = f"{fit.model} {target} = {fit.width:.4g}"
        renders = [
            layout.Cell([RENDERER, f"before: {was}"], rgba=before.rgba),
            layout.Cell([RENDERER, f"after: {now}"], rgba=after.rgba),
            layout.Cell(
                ["residual", "|before - after|"], diff=(before.rgba, after.rgba), notes=layout.figure_lines(figures)
            ),
        ]
        rows, row_titles = [renders], ["renders"]
        index = next(i for i, ob in enumerate(desc.objects) if ob.material == name)
        missing = lobes.can_plot()
        try:
            N, L, V = plans.highlight(desc, index)
            size = before.rgba.shape[1::-1]
            drawn = [source, lobes.Lobe(fit.model, fit.params, min(ks, 1.0))]
            if not missing:
                picture = lobes.picture(drawn, N, L, V, size)
                rows.append([layout.Cell(["lobes", f"{was} / {now}"], picture=picture)])
                row_titles.append("lobes")
        except ValueError as err:  # the material's object is out of view, or no light: no lobe row
            missing = str(err)
        notes = [
            f"Fit: least squares on the lobes (core/fitting.py), residual {fit.residual:.4f} at {now}, scale "
            f"{fit.scale:.4g}; the closed-form map (core/reflection/translate.py) gives {target} = {closed.width:.4g},"
            f" residual {closed.residual:.4f}. k_s {source.weight:.4g} -> {min(ks, 1.0):.4g}"
            + (f" (the fit asks {ks:.4g}: held at 1)." if ks > 1.0 else "."),
            *([f"No lobe row: {missing}."] if missing else []),
        ]
        record = {
            "sheet": "match",
            "material": name,
            "source": {"model": source.model, "params": source.params, "ks": source.weight},
            "fit": {"model": fit.model, "params": fit.params, "scale": fit.scale, "residual": fit.residual},
            "closed": {"width": closed.width, "scale": closed.scale, "residual": closed.residual},
            "comparisons": [{"kind": "difference", "a": "before", "b": "after", **figures}],
            "notes": notes,
        }
        stem = f"{bpy.path.clean_name(context.scene.name)}-match-{bpy.path.clean_name(name)}-{fit.model}"
        title = f"{name}: {was} matched with {now}"
        return save_sheet(context, rows, title, row_titles, record, stem, f"Match With Model on {name!r}")


CLASSES = (ILLUMINATION_LAB_OT_match_model,)


register, unregister = bpy.utils.register_classes_factory(CLASSES)
