"""Build a comparison sheet of the camera view: one render per registered renderer, then |first - each|.

The renders are the Render View operator's (the node path in place, the others from the scene's
description), so the sheet compares exactly what the buttons show; sheets.layout lays it out and saves
it (PNG, EXR, JSON, CSV) as samples/sheets.py does. The ready-made sheets of samples/sheets.py (the
slide deck, term breakdown, sweeps) rebuild the lab scene for every row, which from the interface
would replace the scene being worked on, so they stay on the command line.
"""

import datetime
import time

import bpy

from ..addon import preferences
from ..core import metrics
from ..core.scene import SceneError
from ..renderers.registry import RENDERERS
from ..sheets import layout
from ..sheets.cells import one_line
from .polls import NeedsCameraAndSlides
from .view import description, load_image, render_view, show_image, write_render

SHEET_FOLDER = "sheets"


def save_sheet(context, rows: list[list], title: str, row_titles: list[str], record: dict, name: str, command: str):
    """Compose the cells with the standard footer (`command`: how it was made) and the record's notes, save
    the sheet's PNG, EXR, JSON and CSV as <output folder>/sheets/<name>.* and show the PNG; returns the paths
    (the other sheet operators' too)."""
    today = datetime.date.today().isoformat()
    footer = [*layout.footer(bpy.app.version_string, today, command), *record.get("notes", [])]
    composed = layout.compose(rows, title, footer, row_titles)
    folder = preferences.output_folder(context) / SHEET_FOLDER
    folder.mkdir(parents=True, exist_ok=True)
    record = {"blender": bpy.app.version_string, "date": today, **record}
    paths = layout.save(composed, folder / name, record, record.get("comparisons", []))
    show_image(context, load_image(paths["png"]))
    return paths


def sheet_rows(results: dict, errors: dict) -> tuple[list[list], list[dict]]:
    """Two rows, every render then |first - each other|, and the figures of each difference."""
    names = sorted([*results, *errors], key=list(RENDERERS).index)
    renders, differences, figures = [], [], []
    for name in names:
        result = results.get(name)
        if result is None:
            renders.append(layout.Cell([name], error=errors[name]))
        else:
            renders.append(layout.Cell([name, f"{result.seconds['render']:.2f} s"], rgba=result.rgba))
    first = names[0]
    for name in names[1:]:
        title = f"|{first} - {name}|"
        if first in errors or name in errors:
            differences.append(
                layout.Cell([title], error=f"no comparison: {first if first in errors else name} failed")
            )
            continue
        m = metrics.compare(results[first].rgba, results[name].rgba)
        figures.append({"kind": "difference", "a": first, "b": name, **m})
        differences.append(
            layout.Cell([title], diff=(results[first].rgba, results[name].rgba), notes=layout.figure_lines(m))
        )
    return [renders, differences], figures


class ILLUMINATION_LAB_OT_build_sheet(NeedsCameraAndSlides, bpy.types.Operator):
    """Render the camera view with every renderer and save a sheet of the renders and their differences"""

    bl_idname = "illumination_lab.build_sheet"
    bl_label = "Build Comparison Sheet"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        scene = context.scene
        wm = context.window_manager
        names = list(RENDERERS)
        wm.progress_begin(0, len(names) + 1)
        start = time.perf_counter()
        results, errors = {}, {}
        try:
            folder = preferences.output_folder(context)
            desc = description(scene)  # one message for a scene no renderer can take
            # Every renderer's column is on the sheet: one that cannot render this scene says why in its cell.
            refused = {n: f"cannot render this scene: {r}" for n in names if (r := RENDERERS[n].cannot_render(desc))}
            errors.update(refused)
            stem = bpy.path.clean_name(scene.name)
            for step, name in enumerate((n for n in names if n not in refused), start=1):
                try:
                    results[name] = render_view(context, name)
                    write_render(folder / "renders", stem, name, results[name])
                except Exception as err:  # as on the command line's sheets: the cell shows the failure
                    errors[name] = one_line(err)
                wm.progress_update(step)
            if not results:
                raise RuntimeError("; ".join(f"{n}: {e}" for n, e in errors.items()))
            rows, figures = sheet_rows(results, errors)
            title = f"{scene.name}: every renderer on the camera view"
            record = {
                "sheet": stem,
                "renderers": names,
                "failed": errors,
                "comparisons": figures,
                "seconds": {n: r.seconds for n, r in results.items()},
            }
            command = f"Build Comparison Sheet on scene {scene.name!r}"
            row_titles = ["renders", f"|{names[0]} - each|"]
            paths = save_sheet(context, rows, title, row_titles, record, f"{stem}-sheet", command)
        except (SceneError, ValueError, OSError, RuntimeError, ImportError) as err:  # ImportError: no FLIP wheel
            self.report({"ERROR"}, f"Sheet: {err}")
            return {"CANCELLED"}
        finally:
            wm.progress_end()
        if errors:
            self.report({"WARNING"}, f"Sheet built without {', '.join(errors)}: {'; '.join(errors.values())}")
        self.report({"INFO"}, f"Sheet: {time.perf_counter() - start:.1f} s -> {paths['png']}")
        return {"FINISHED"}


CLASSES = (ILLUMINATION_LAB_OT_build_sheet,)


register, unregister = bpy.utils.register_classes_factory(CLASSES)
