"""Comparison sheets: renders side by side, difference maps and error figures, with the PyPI bpy or in Blender.

    python samples/sheets.py slides [--preset NAME ...] [--renderers nodes,reference,cycles:spp=16]
    python samples/sheets.py terms [--preset fog]
    python samples/sheets.py sweep --sweep n=1,5,20,40,200 [--preset rgb]
    python samples/sheets.py models [--preset model-ladder]
    python samples/sheets.py renderers [--preset NAME ...] [--renderers cycles,mitsuba]
    blender -b -P samples/sheets.py -- slides --out out

Common options: --size W H, --out DIR (default out), --jobs N (default: the number of cores), --cache DIR
(default OUT/cache) or --no-cache, --executor dask --scheduler ADDRESS (the cells on a Dask cluster,
docs/dask.md; the default, local, renders them on this machine). A column is a renderer name with any of
its options (spp, depth) after colons: cycles:spp=16:depth=2; on the models sheet each renderer is a row.
--probe X Y prints the pixel inspector's numbers (core/probe.py) for every scene of the sheet and each
cell's value there, and writes the lobe plot of that pixel as OUT/NAME-probe-X-Y-<row>.png (on the models
sheet, one per model). The renderers sheet compares two renderers (default cycles,mitsuba) on the deck's
presets both render, each row saying whether they compute the same image. Writes OUT/NAME.png, .exr,
.json and .csv, and every render as OUT/renders/<row>-<renderer>.exr with its JSON scene record. Bad
arguments: one line on stderr, exit code 2, nothing written; so is a renderer that cannot render a row
(say, EEVEE and a scene of two lights), a Dask scheduler that cannot be reached, and an output that
cannot be written, checked before any work where it can be (--name is a file name in --out, no folder; a
folder in the way; a folder that takes no file; a size the address-space limit leaves no room for), or
else when it fails (a full disk). A cell that fails is marked on the sheet, which is still written, and
the exit code is 1. SIGINT, SIGTERM or SIGHUP: one line, exit 128 + the signal's number
(core/interrupt.py).
"""

from __future__ import annotations

import argparse
import datetime
import os
import re
import shlex
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import lab

lab.load()  # at import: spawned workers unpickle illumination_lab.* after importing this script
from illumination_lab.core import exr, interrupt, lobes, metrics, presets, probe  # noqa: E402
from illumination_lab.core.scene import SceneError  # noqa: E402
from illumination_lab.renderers.registry import OPTIONS, RENDERERS, conflict  # noqa: E402
from illumination_lab.sheets import cells, executors, layout, plans  # noqa: E402

SHEETS = ("slides", "terms", "sweep", "models", "renderers")
DEFAULT_PRESET = {"terms": "fog", "sweep": "rgb", "models": "model-ladder"}


class Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2, as every entry point does
        self.exit(2, f"sheets.py: error: {message}\n")


def arguments(argv: list[str]) -> argparse.Namespace:
    parser = Parser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "sheet",
        choices=SHEETS,
        help="slides: the deck; terms: term breakdown; sweep; models: the model ladder; renderers: a pair",
    )
    parser.add_argument(
        "--preset", action="append", help="slides, renderers: these presets (default: the deck); others: one"
    )
    parser.add_argument(
        "--renderers", help="comma-separated columns, NAME[:OPTION=N...]; the first is compared with each other one"
    )
    parser.add_argument("--sweep", help="sweep only: KEY=V1,V2,... for a material parameter, e.g. n=1,5,20,40,200")
    parser.add_argument("--size", nargs=2, type=int, default=presets.DEFAULT_RESOLUTION, metavar=("W", "H"))
    parser.add_argument("--out", type=Path, default=Path("out"), help="output folder (default: out)")
    parser.add_argument("--name", help="file stem of the sheet (default: slides, terms-PRESET, sweep-PRESET-KEY)")
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="worker processes (default: cores)")
    parser.add_argument("--cache", type=Path, help="cache folder (default: OUT/cache)")
    parser.add_argument("--no-cache", action="store_true", help="render every cell, read and write no cache")
    parser.add_argument(
        "--executor", choices=executors.EXECUTORS, default="local", help="where the cells render (default: local)"
    )
    parser.add_argument("--scheduler", metavar="ADDRESS", help="--executor dask: the scheduler, e.g. tcp://host:8786")
    parser.add_argument("--probe", nargs=2, type=int, metavar=("X", "Y"), help="inspect pixel X, Y (from top left)")
    args = parser.parse_args(argv)
    if not all(1 <= v <= 8192 for v in args.size):
        parser.error(f"--size {args.size[0]} {args.size[1]}: width and height must be in [1, 8192]")
    if args.jobs < 1:
        parser.error(f"--jobs {args.jobs}: give at least 1")
    if args.probe and not all(0 <= v < n for v, n in zip(args.probe, args.size, strict=True)):
        parser.error(f"--probe {args.probe[0]} {args.probe[1]}: outside the {args.size[0]} x {args.size[1]} image")
    if (args.sweep is None) == (args.sheet == "sweep"):
        parser.error("--sweep KEY=V1,V2,... is needed by the sweep sheet and only by it")
    if args.sheet not in ("slides", "renderers") and args.preset and len(args.preset) > 1:
        parser.error(f"the {args.sheet} sheet takes one --preset, got {len(args.preset)}")
    for name in args.preset or []:
        if name not in presets.PRESETS:
            parser.error(f"unknown preset {name!r}; known: {', '.join(presets.PRESETS)}")
    if args.out.exists() and not args.out.is_dir():
        parser.error(f"--out {args.out}: exists and is not a folder")
    if args.name is not None and (Path(args.name).name != args.name or args.name in ("", ".", "..")):
        parser.error(f"--name {args.name}: give a file name, with no folder: the sheet goes in --out")
    if (args.executor == "dask") != (args.scheduler is not None):
        parser.error("--scheduler ADDRESS goes with --executor dask, and only with it")
    return args


def column(spec: str) -> plans.Column:
    """'cycles:spp=16' -> Column('cycles', (('spp', 16),)), or a one-line error (exit 2)."""
    name, *options = spec.split(":")
    if name not in RENDERERS:
        Parser().error(f"--renderers: unknown renderer {name!r}; known: {', '.join(RENDERERS)}")
    parsed = []
    for option in options:
        key, _, value = option.partition("=")
        if key not in RENDERERS[name].options:
            takes = ", ".join(RENDERERS[name].options) or "none"
            Parser().error(f"--renderers {spec}: {name} takes no option {key!r} (it takes: {takes})")
        try:
            parsed.append((key, OPTIONS[key].parse(value)))
        except ValueError as err:
            Parser().error(f"--renderers {spec}: {key}: {err}")
    clash = conflict([key for key, _ in parsed])
    if clash:
        Parser().error(f"--renderers {spec}: {clash}")
    return plans.Column(name, tuple(parsed))


def plan(args) -> plans.Plan:
    """The sheet's rows and columns, or a one-line error (exit 2)."""
    try:
        given = args.renderers.split(",") if args.renderers else None
        specs = given or plans.default_renderers(args.sheet, RENDERERS)
    except ValueError as err:  # the renderers sheet's default pair, not here
        Parser().error(str(err))
    cols, size = [column(spec) for spec in specs], tuple(args.size)
    if args.sheet == "slides":
        return plans.slide_deck(args.preset or list(presets.SLIDES), size, cols)
    if args.sheet == "renderers":
        version = cells.blender_version()  # from bpy's metadata: no bpy imported here
        blender = tuple(int(x) for x in version.split(".")[:2]) if version else None
        try:
            p = plans.renderer_pair(args.preset or list(presets.SLIDES), size, cols, blender)
        except ValueError as err:
            Parser().error(str(err))
        for note in p.notes:
            print(note)
        return p
    name = (args.preset or [DEFAULT_PRESET[args.sheet]])[0]
    if args.sheet == "terms":
        return plans.term_breakdown(name, size, cols)
    if args.sheet == "models":
        try:
            return plans.model_sheet(name, size, cols)
        except ValueError as err:  # a preset whose materials have no width to translate, or no light
            Parser().error(f"models sheet of {name}: {err}")
    try:
        key, values = plans.parse_sweep(args.sweep)
        return plans.sweep(name, key, values, size, cols)
    except (ValueError, SceneError) as err:
        Parser().error(str(err))


def refuse_what_cannot_render(p: plans.Plan) -> None:
    """A one-line error (exit 2) for the first cell whose renderer cannot render its row, before any work."""
    for r, row in enumerate(p.rows):
        for c in range(p.width):
            scene, col, _ = p.cell(r, c)
            reason = RENDERERS[col.renderer].cannot_render(scene)
            if reason:
                Parser().error(f"--renderers {col.label} cannot render row {row.id}: {reason}")


def refuse_what_cannot_be_written(args, p: plans.Plan) -> None:
    """A one-line error (exit 2), before any work, where the sheet's files, its renders' or the cache's cannot
    be written (a folder in the way, a folder that takes no file), or do not fit in the address space."""
    stem = args.out / (args.name or p.name)
    paths = [stem.with_name(f"{stem.name}.{ext}") for ext in ("png", "exr", "json", "csv")]  # probe plots beside
    where = [(r, c) for r in range(len(p.rows)) for c in range(p.width)]
    paths += [args.out / "renders" / f"{p.stem(r, c)}.{ext}" for r, c in where for ext in ("exr", "json")]
    reason = exr.cannot_write(paths)
    if not reason and not args.no_cache:
        reason = exr.cannot_write_in(args.cache or args.out / "cache")
    if reason:
        Parser().error(f"--out {args.out}: {reason}")
    too_big = lab.too_big(*args.size, kept=2 * len(where))  # each cell's image, and its copy on the sheet
    if too_big:
        Parser().error(f"--size: {too_big}")


def progress_printer(p: plans.Plan):
    """A progress callback printing one line per cell: i/N, row, renderer, render time or state, ETA."""
    n = p.width

    def show(done: int, total: int, index: int, outcome, eta) -> None:
        if outcome.cached:
            state = "cached"
        elif outcome.error:
            state = f"FAILED ({outcome.error})"
        else:
            state = f"{outcome.seconds.get('render', 0.0):.2f} s" + reached(outcome.settings)
        if outcome.retries:
            state += f" (retried: {retried(outcome)})"
        eta_text = f", ETA {eta:.0f} s" if eta is not None else ""
        print(
            f"[{done:{len(str(total))}d}/{total}] {cell_label(p, index // n, index % n)}: {state}{eta_text}", flush=True
        )

    return show


def reached(settings: dict) -> str:
    """What a cell stopped by noise reached (renderers/cycles.py until_noise), for its progress line."""
    s = settings.get("sampling")
    if not s:
        return ""
    verdict = "<=" if s["reached"] else "> (not reached)"
    spp = "" if s["samples_mean"] is None else f" at {s['samples_mean']:.0f} spp"
    return f", RMSE {s['rmse_estimate']:.2g} {verdict} {s['target_rmse']:g}{spp}"


def time_split(p: plans.Plan, outcomes, cells_wall: float, assembly: float, wall: float) -> dict:
    """Where the sheet's time went: Blender's start-up in each process that rendered, each column's cells
    (their time where they rendered, summed over the workers), the cells' wall time, the sheet's assembly."""
    n = len(p.columns)
    startups = [o.startup for o in outcomes if o.startup is not None]
    columns = {c.label: 0.0 for c in p.columns}
    for i, o in enumerate(outcomes):
        columns[p.columns[i % n].label] += o.wall
    return {
        "startup": sum(startups),
        "startup_processes": len(startups),
        "columns": columns,
        "cells": cells_wall,
        "assembly": assembly,
        "wall": wall,
    }


def split_line(t: dict, ran: str) -> str:
    startup = f"Blender start-up {t['startup']:.1f} s ({t['startup_processes']} processes)"
    columns = ", ".join(f"{label} {seconds:.1f} s" for label, seconds in t["columns"].items())
    return (
        f"time: {startup}; cells, summed over where they rendered: {columns}; the cells {t['cells']:.1f} s with "
        f"{ran}; sheet assembly {t['assembly']:.1f} s; {t['wall']:.1f} s in all"
    )


def retried(outcome) -> str:
    """A cell whose worker died before it finished (executors.Dask), said in one line."""
    times = "once" if outcome.retries == 1 else f"{outcome.retries} times"
    return f"its worker died {times}; rendered by {outcome.worker or 'no worker'}"


def export_render(folder: Path, stem: str, row, column, outcome) -> str:
    """The render as float EXR beside its JSON scene record (a valid render.py --scene input)."""
    path = folder / f"{stem}.exr"
    settings = {**outcome.settings, **dict(column.options)}
    exr.write_render(path, outcome.rgba, outcome.scene, column.renderer, outcome.seconds, settings, preset=row.preset)
    return f"renders/{path.name}"


def render_cell(
    r: int, c: int, row, column, title: str, stem: str, task, outcome, renders: Path, executor: str = "local"
):
    """The sheet cell of one render (`title`: its column's), its JSON record and its CSV line."""
    seconds = outcome.seconds.get("render")
    timing = title
    if seconds is not None:
        timing += f"  {seconds:.3f} s" if seconds < 0.1 else f"  {seconds:.2f} s"
        timing += " (cached)" if outcome.cached else ""
    widest = f"{title}  000.000 s (cached)"
    cell = layout.Cell([row.label, timing, row.varying], rgba=outcome.rgba, error=outcome.error, widest=widest)
    record = {"row": r, "column": c, "renderer": column.renderer, "options": dict(column.options), "key": task.key}
    record |= {"cached": outcome.cached, "error": outcome.error, "seconds": outcome.seconds}
    record |= {"settings": outcome.settings, "render": None}
    if executor == "dask":
        record |= {"worker": outcome.worker, "retries": outcome.retries}
    if outcome.rgba is not None:
        record["render"] = export_render(renders, stem, row, column, outcome)
    line = {"kind": "render", "row": row.id, "a": title, "b": "", "seconds": seconds}
    line |= {"build_seconds": outcome.seconds.get("build"), "cached": outcome.cached, "error": outcome.error}
    return cell, record, line


def difference_cell(r: int, c: int, row, first: str, column: str, base, outcome, measured: dict | None):
    """The sheet cell of |first - column| (their columns' titles) with its figures (`measured`:
    metrics.compare's, None where a render failed), its record and CSV line."""
    title = f"|{first} - {column}|"
    figures = {"row": r, "column": c, "a": first, "b": column, "error": None}
    if measured is None:
        figures["error"] = f"no comparison: {first if base.rgba is None else column} failed"
        cell = layout.Cell([row.label, title, row.varying], error=figures["error"])
    else:
        figures |= measured
        notes = layout.figure_lines(figures)
        cell = layout.Cell([row.label, title, row.varying], diff=(base.rgba, outcome.rgba), notes=notes)
    line = {"kind": "difference", "row": row.id, **{k: v for k, v in figures.items() if k not in ("row", "column")}}
    return cell, figures, line


def assemble(p: plans.Plan, tasks, outcomes, renders: Path, store: cells.Cache, executor: str = "local", jobs: int = 1):
    """The grid of cells, row by row (renders, then the differences of p.differences(), by default from the
    first column), then the plan's pictures, with the records of the renders and of the comparisons, and the
    CSV table; each render is exported to `renders`. The figures not in the cache are computed in `jobs`
    worker processes (FLIP holds the GIL), each distinct pair once, as the renders are exported here."""
    renders.mkdir(exist_ok=True)
    n = p.width

    def pair(r: int, a: int, b: int) -> tuple[str, str] | None:
        """The render keys of row r's columns a and b, or None where either render failed."""
        both = outcomes[r * n + a].rgba is not None and outcomes[r * n + b].rgba is not None
        return (tasks[r * n + a].key, tasks[r * n + b].key) if both else None

    images = {}  # render keys -> the two renders, each distinct pair once
    for r in range(len(p.rows)):
        for a, b in p.differences():
            if pair(r, a, b):
                images.setdefault(pair(r, a, b), (outcomes[r * n + a].rgba, outcomes[r * n + b].rgba))
    figures = {keys: store.figures(*keys) for keys in images}
    missing = [keys for keys, known in figures.items() if known is None]
    rendered = []

    def export() -> None:
        for r, row in enumerate(p.rows):
            for c in range(n):
                _, column, title = p.cell(r, c)
                i = r * n + c
                rendered.append(
                    render_cell(r, c, row, column, title, p.stem(r, c), tasks[i], outcomes[i], renders, executor)
                )

    computed = executors.map_in_processes(metrics.compare, [images[keys] for keys in missing], jobs, export)
    for keys, measured in zip(missing, computed, strict=True):
        store.put_figures(*keys, measured)
        figures[keys] = measured
    grid, records, comparisons, table = [], [], [], []
    for r, row in enumerate(p.rows):
        line = []
        for cell, record, csv_line in rendered[r * n : (r + 1) * n]:
            line.append(cell)
            records.append(record)
            table.append(csv_line)
        for k, (a, b) in enumerate(p.differences()):
            titles = p.cell(r, a)[2], p.cell(r, b)[2]
            base, other, measured = outcomes[r * n + a], outcomes[r * n + b], figures.get(pair(r, a, b))
            cell, comparison, csv_line = difference_cell(r, n + k, row, *titles, base, other, measured)
            line.append(cell)
            comparisons.append(comparison)
            table.append(csv_line)
        grid.append(line)
    size = next((o.rgba.shape[1::-1] for o in outcomes if o.rgba is not None), (320, 160))
    if p.pictures:
        grid.append([picture_cell(picture, size) for picture in p.pictures])
    if p.slices:
        grid.append([s.cell(tuple(size)) for s in p.slices])
    return grid, records, comparisons, table


def picture_cell(picture: plans.Picture, size) -> layout.Cell:
    """A picture of the plan (a lobe plot), drawn at the renders' size."""
    image = lobes.picture(list(picture.lobes), picture.N, picture.L, picture.V, tuple(size))
    return layout.Cell(["lobes", picture.title], picture=image)


def connect(args) -> executors.Local | executors.Dask:
    """The executor --executor names (--jobs for local), or a one-line error (exit 2) before any work."""
    jobs, reason = args.jobs, cells.serial_reason()
    if args.executor == "local" and jobs > 1 and reason:
        print(f"note: the cells render in this process (--jobs 1): {reason}")
        jobs = 1
    try:
        return executors.make(args.executor, jobs, args.scheduler)
    except executors.ExecutorError as err:
        Parser().error(str(err))


def cell_label(p: plans.Plan, r: int, c: int) -> str:
    """Cell (r, c) in one line, as the progress lines and the executors' reports name it."""
    _, column, title = p.cell(r, c)
    return f"{p.rows[r].id} / {title + ' / ' if p.headers else ''}{column.label}"


def build(args, argv: list[str], p: plans.Plan, executor) -> int:
    """Render every cell (cached, by `executor`), compose the sheet and write its files."""
    start = time.perf_counter()
    tasks = []
    for r in range(len(p.rows)):
        for c in range(p.width):
            scene, column, _ = p.cell(r, c)
            tasks.append(cells.make_task(scene, column.renderer, column.options, cell_label(p, r, c)))
    store = cells.Cache(None if args.no_cache else (args.cache or args.out / "cache"))
    args.out.mkdir(parents=True, exist_ok=True)
    needs_blender = any(RENDERERS[c.renderer].needs_blender for c in p.columns)
    outcomes = cells.run(tasks, executor, store, progress_printer(p))
    interrupt.check()  # nothing published after a signal recorded during the cells
    rendered = time.perf_counter()
    grid, records, comparisons, table = assemble(
        p, tasks, outcomes, args.out / "renders", store, executor.name, args.jobs
    )
    blender = (cells.blender_version() if needs_blender else None) or "not used"
    command = rebuild_command(argv)
    today = datetime.date.today().isoformat()
    summaries = "; ".join(f"{c.renderer}: {RENDERERS[c.renderer].summary}" for c in p.columns)
    footer = [*layout.footer(blender, today, command), summaries, *p.notes]
    titles = [row.title for row in p.rows] + ["lobes"] * bool(p.pictures) + ["slices"] * bool(p.slices)
    composed = layout.compose(grid, p.title, footer, titles)
    for item in records + comparisons:
        item["box"] = composed.images.get((item["row"], item["column"]))
        item["label_box"] = composed.labels[item["row"], item["column"]]
    failed = sum(1 for o in outcomes if o.error)
    record = {
        "sheet": p.name,
        "title": p.title,
        "command": command,
        "argv": argv,
        "blender": blender,
        "date": today,
        "code_version": cells.code_version(),
        "resolution": list(args.size),
        "columns": [{"renderer": c.renderer, "options": dict(c.options), "label": c.label} for c in p.columns],
        "headers": list(p.headers),
        "pairs": [list(pair) for pair in p.differences()],
        "rows": [
            {"id": row.id, "title": row.title, "preset": row.preset, "label": row.label, "varying": row.varying}
            | ({"expectation": row.expectation} if row.expectation else {})
            for row in p.rows
        ],
        "cells": records,
        "comparisons": comparisons,
        "cache": {
            "folder": None if store.folder is None else str(store.folder),
            "hits": sum(o.cached for o in outcomes),
            "renders": len({t.key for t, o in zip(tasks, outcomes, strict=True) if not o.cached}),
            "failed": failed,
            "figure_hits": store.figure_hits,
        },
        "jobs": executor.jobs if executor.name == "local" else None,
        "heat_map": {"of": "largest channel of |A - B|", "scale": "log10", "range": [10**e for e in layout.LOG_RANGE]},
        "png": layout.PNG_TRANSFORM,
        "image_size": [composed.display.shape[1], composed.display.shape[0]],
        "notes": p.notes,
        "pictures": [
            {
                "title": pic.title,
                "lobes": [lobe.model for lobe in pic.lobes],
                "box": composed.images.get((len(p.rows), c)),
            }
            for c, pic in enumerate(p.pictures)
        ],
        "slices": [
            {"title": s.title, "box": composed.images.get((len(p.rows) + bool(p.pictures), c))}
            for c, s in enumerate(p.slices)
        ],
    }
    if executor.name == "dask":
        retries = {t.key: o.retries for t, o in zip(tasks, outcomes, strict=True) if o.retries}
        record["executor"] = {**executor.describe(), "retried": [{"key": k, "retries": n} for k, n in retries.items()]}
    if executor.name == "local":
        ran = f"--jobs {executor.jobs}"
    else:
        ran = f"{executor.workers} Dask worker{'s' if executor.workers != 1 else ''}"
    composed_at = time.perf_counter()  # the JSON's times stop here, before it is written; the printed ones after
    record["seconds"] = time_split(p, outcomes, rendered - start, composed_at - rendered, composed_at - start)
    paths = layout.save(composed, args.out / (args.name or p.name), record, table)
    done = time.perf_counter()
    t = {**record["seconds"], "assembly": done - rendered, "wall": done - start}
    hits = record["cache"]["hits"]
    retried_text = f", {len(record['executor']['retried'])} retried" if executor.name == "dask" else ""
    print(f"{len(tasks)} cells: {hits} from the cache, {failed} failed{retried_text}")
    print(split_line(t, ran))
    print(f"sheet: {paths['png'].resolve()} (+ .exr .json .csv)")
    if args.probe:
        inspect(p, outcomes, *args.probe, args.out / (args.name or p.name))
    return 1 if failed else 0


WHERE = ("--jobs", "--executor", "--scheduler")  # where the cells render: nothing on the sheet changes


def inspect(p: plans.Plan, outcomes, x: int, y: int, stem: Path) -> None:
    """--probe: for each distinct scene of the sheet, the inspector's numbers on the reference's geometry and
    the value at the pixel of every cell rendering it; the lobe plot of the pixel's geometry beside the sheet."""
    n, found = p.width, {}
    for r, row in enumerate(p.rows):
        for c in range(n):
            scene, column, title = p.cell(r, c)
            name = f"{row.id}-{re.sub(r'[^A-Za-z0-9.]+', '_', title)}" if p.headers else row.id
            images = found.setdefault(id(scene), (scene, name, {}))[2]
            if outcomes[r * n + c].rgba is not None:
                images[f"{row.title} {title}" if p.headers else column.label] = outcomes[r * n + c].rgba
    for scene, name, images in found.values():
        result = probe.probe(scene, x, y)
        print(f"-- {name}")
        print("\n".join(probe.lines(result, images)))
        fig = probe.figure(scene, result)
        if fig is not None:
            lobes.save(fig, stem.with_name(f"{stem.name}-probe-{x}-{y}-{name}.png"))


def rebuild_command(argv: list[str]) -> str:
    """The command line that rebuilds the sheet; WHERE's options are left out, as they change nothing on it."""
    kept, skip = [], False
    for arg in argv:
        if skip or arg.startswith(tuple(f"{option}=" for option in WHERE)):
            skip = False
        elif arg in WHERE:
            skip = True
        else:
            kept.append(arg)
    return shlex.join(["python", "samples/sheets.py", *kept])


def main(argv: list[str]) -> int:
    interrupt.catch("sheets.py: interrupted by {}: the sheet is not written".format)
    try:
        try:
            return sheet(argv)
        except Exception:  # after a signal, a failure is its doing (a worker the same Ctrl-C ended)
            interrupt.check()
            raise
    except interrupt.Interrupted as err:
        return interrupt.say(err)


def sheet(argv: list[str]) -> int:
    args = arguments(argv)
    p = plan(args)
    refuse_what_cannot_render(p)
    refuse_what_cannot_be_written(args, p)
    executor = connect(args)
    try:
        return build(args, argv, p, executor)
    except executors.ExecutorError as err:  # the cluster lost mid-sheet: what came back is in the cache
        print(f"sheets.py: error: {err}", file=sys.stderr)
        return 1
    except OSError as err:  # a full disk, a file-size limit: each file written atomically, new or as it was
        Parser().error(f"--out {args.out}: the sheet is not written ({' '.join(str(err).split())})")
    finally:
        if executor.name == "dask":
            executor.close()


if __name__ == "__main__":
    sys.exit(main(lab.arguments()))
