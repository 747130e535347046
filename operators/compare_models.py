"""Compare Models: the models sheet (sheets/plans.py model_sheet) of the active scene, built from the panel.

Every sphere takes each model of the ladder in turn at its matched width, rendered by one renderer (the
numpy reference by default: the scene being worked on is never rebuilt; the node path builds its constant
graphs in a scratch scene), then the differences of consecutive models with the sheets' figures and a row
of lobe plots, saved and shown as the other sheets are (operators/sheet.py).
"""

from __future__ import annotations

import time

import bpy

from ..core import lobes, metrics, reflection
from ..core.scene import SceneError
from ..renderers.registry import RENDERERS
from ..sheets import layout, plans
from ..sheets.cells import one_line
from .polls import NeedsCameraAndSlides
from .sheet import save_sheet
from .view import description


def grid(plan: plans.Plan, results: list) -> tuple[list[list], list[dict]]:
    """The plan's cells from its renders (a Result or an error string each, row by row): renders, the
    differences of its pairs with their figures, then its pictures and its slices."""
    rows, figures, n = [], [], plan.width
    for r in range(len(plan.rows)):
        line, done = [], results[r * n : (r + 1) * n]
        titles = [plan.cell(r, c)[2] for c in range(n)]
        for title, result in zip(titles, done, strict=True):
            if isinstance(result, str):
                line.append(layout.Cell([plan.rows[r].title, title], error=result))
            else:
                line.append(
                    layout.Cell([plan.rows[r].title, f"{title}  {result.seconds['render']:.2f} s"], rgba=result.rgba)
                )
        for a, b in plan.differences():
            head = [plan.rows[r].title, f"|{titles[a]} - {titles[b]}|"]
            if isinstance(done[a], str) or isinstance(done[b], str):
                line.append(layout.Cell(head, error="no comparison: a render failed"))
                continue
            m = metrics.compare(done[a].rgba, done[b].rgba)
            figures.append({"kind": "difference", "row": plan.rows[r].id, "a": titles[a], "b": titles[b], **m})
            line.append(layout.Cell(head, diff=(done[a].rgba, done[b].rgba), notes=layout.figure_lines(m)))
        rows.append(line)
    size = next((x.rgba.shape[1::-1] for x in results if not isinstance(x, str)), (320, 160))
    if not lobes.can_plot():  # no lobe row without matplotlib; the caller notes why
        rows.append(
            [
                layout.Cell(["lobes", p.title], picture=lobes.picture(list(p.lobes), p.N, p.L, p.V, size))
                for p in plan.pictures
            ]
        )
    rows.append([s.cell(tuple(size)) for s in plan.slices])  # numpy alone: always
    return rows, figures


class ILLUMINATION_LAB_OT_compare_models(NeedsCameraAndSlides, bpy.types.Operator):
    """Render the camera view with every sphere in each model of the ladder (Phong, Blinn-Phong, normalised
    Blinn-Phong, Beckmann, GGX) at matched widths, and show the sheet of their differences and lobes"""

    bl_idname = "illumination_lab.compare_models"
    bl_label = "Compare Models"
    bl_options = {"REGISTER", "UNDO"}

    renderer: bpy.props.StringProperty(name="Renderer", description="The render path", default="reference")

    def execute(self, context):
        scene, start = context.scene, time.perf_counter()
        if self.renderer not in RENDERERS:
            self.report({"ERROR"}, f"unknown renderer {self.renderer!r}; known: {', '.join(RENDERERS)}")
            return {"CANCELLED"}
        wm = context.window_manager
        wm.progress_begin(0, len(reflection.ladder()))
        try:
            stem = bpy.path.clean_name(scene.name)
            plan = plans.model_sheet(stem, None, [plans.Column(self.renderer)], desc=description(scene))
            results = []
            for c in range(plan.width):
                desc, column, _ = plan.cell(0, c)
                reason = RENDERERS[column.renderer].cannot_render(desc)
                try:
                    results.append(
                        f"cannot render this scene: {reason}" if reason else RENDERERS[column.renderer].run(desc)
                    )
                except Exception as err:  # as on the command line's sheets: the cell shows the failure
                    results.append(one_line(err))
                wm.progress_update(c + 1)
            rows, figures = grid(plan, results)
            record = {"sheet": plan.name, "headers": list(plan.headers), "comparisons": figures, "notes": plan.notes}
            record["scene"] = plan.rows[0].scene.to_dict()  # what was compared: the scene as it is now
            missing = lobes.can_plot()
            if missing:
                record["notes"] = [*plan.notes, f"No lobe row: {missing}."]
            command = f"Compare Models on scene {scene.name!r} ({self.renderer})"
            titles = [r.title for r in plan.rows] + ["lobes"] * (not missing) + ["slices"]
            paths = save_sheet(context, rows, plan.title, titles, record, plan.name, command)
        except (SceneError, ValueError, OSError, ImportError) as err:  # ImportError: no FLIP wheel
            self.report({"ERROR"}, f"Compare Models: {err}")
            return {"CANCELLED"}
        finally:
            wm.progress_end()
        self.report({"INFO"}, f"Compare Models: {time.perf_counter() - start:.1f} s -> {paths['png']}")
        return {"FINISHED"}


CLASSES = (ILLUMINATION_LAB_OT_compare_models,)


register, unregister = bpy.utils.register_classes_factory(CLASSES)
