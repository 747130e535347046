"""The renders behind a comparison sheet: one task per cell, cached by content, run here or in worker processes.

A cell's key is a SHA-256 of everything that decides its pixels: the scene description, the renderer's
name and options, the Blender version (for Blender renderers) and the code version, a hash of the
add-on's source files (less the sheet-only modules, which shape the sheet, not the renders). A renderer's
settings are a function of those, so they are covered too. The cache keeps each render as
<key>.exr (float32 RGBA, lossless) and <key>.json (the scene as rendered, times, settings).

An executor renders the cells (sheets/executors.py): here, in local `spawn` worker processes, one bpy each
(imported and set up once per worker), or on a Dask cluster. Results are the same arrays a serial run
gives: every renderer is deterministic per pixel, and nothing about a render depends on which process or
machine ran it. A spawned worker unpickles this module by name, so the main script must load the package
when imported, as samples/sheets.py does (samples/lab.py).
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib
import importlib.metadata
import json
import os
import signal
import sys
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path
from typing import Protocol

import numpy as np

from ..core import exr, interrupt
from ..core.scene import Scene
from ..renderers import registry
from ..renderers.registry import RENDERERS

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = __package__.rpartition(".")[0]
SOURCES = ("__init__.py", "blender_manifest.toml", "core", "nodes", "addon", "renderers")
SHEET_ONLY = {"core/metrics.py"}  # shapes the sheets, not the renders


@dataclass(frozen=True)
class Task:
    key: str
    renderer: str
    options: tuple[tuple[str, int], ...]
    scene: dict  # the description as plain data (Scene.to_dict)
    label: str = field(default="", compare=False)  # "row / column", for a worker's log; not part of the key


@dataclass
class Outcome:
    rgba: np.ndarray | None  # (H, W, 4) float32; None when the render failed
    scene: dict | None = None  # as the renderer read it back
    seconds: dict = field(default_factory=dict)  # "build", "render"
    settings: dict = field(default_factory=dict)
    error: str | None = None  # one line: the exception's type and message
    cached: bool = False
    retries: int = 0  # times a worker died while rendering it (then another rendered it: executors.Dask)
    worker: str | None = None  # the Dask worker that rendered it
    wall: float = 0.0  # seconds the cell took where it rendered (0 from the cache)
    startup: float | None = None  # Blender's start-up in the process that rendered it, on its first cell there


@cache
def code_version() -> str:
    """SHA-256 of the add-on's source files that renders depend on."""
    digest = hashlib.sha256()
    for entry in SOURCES:
        paths = [ROOT / entry] if (ROOT / entry).is_file() else sorted((ROOT / entry).rglob("*.py"))
        for path in paths:
            rel = path.relative_to(ROOT).as_posix()
            if rel not in SHEET_ONLY and "__pycache__" not in rel:
                digest.update(rel.encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()


def blender_version() -> str | None:
    """The Blender version ("5.0.1"), without importing bpy where it is not imported yet (see serial_reason)."""
    bpy = sys.modules.get("bpy")
    if bpy is not None:
        return ".".join(map(str, bpy.app.version))
    try:
        return importlib.metadata.version("bpy")
    except importlib.metadata.PackageNotFoundError:
        return None


def serial_reason() -> str | None:
    """Why this process cannot start bpy worker processes, or None if it can."""
    bpy = sys.modules.get("bpy")
    if bpy is None:
        return None
    if bpy.app.binary_path:
        return "inside Blender, whose bundled Python cannot start bpy workers"
    # Importing bpy puts its own scripts/modules (holding a pure-Python `bpy`) on sys.path, which a
    # spawned child inherits: there `import bpy` finds that one and fails.
    return "bpy is already imported in this process, and spawned workers would inherit its module path"


def make_task(desc: Scene, renderer: str, options: tuple[tuple[str, int], ...] = (), label: str = "") -> Task:
    scene = desc.to_dict()
    blender = blender_version() if RENDERERS[renderer].needs_blender else None
    identity = {"scene": scene, "renderer": renderer, "options": list(options), "blender": blender}
    text = json.dumps({**identity, "code": code_version()}, sort_keys=True)
    return Task(_sha256(text), renderer, tuple(options), scene, label)


def _sha256(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()


class Cache:
    """Renders by key in `folder`, and the figures of pairs of them; None for no cache.

    An entry that cannot be read back whole (empty, truncated, garbage, half of it missing: a crash, a
    full disk), or that is not the render its key names (`get`), is computed again, and `note` (print by
    default) gets one line saying so. An EXR without its JSON is a write that did not finish
    (core.exr.commit_pair): absent, silently."""

    def __init__(self, folder: Path | None, note: Callable[[str], None] = print):
        self.folder = Path(folder) if folder is not None else None
        self.figure_hits = 0
        self.note = note

    def _damaged(self, what: str, err: BaseException, again: str) -> None:
        self.note(f"cache: {what} is damaged ({one_line(err)}); {again}")

    def _figures_path(self, key_a: str, key_b: str) -> tuple[str, Path | None]:
        """The figures entry of renders key_a and key_b: keyed by both render keys, the metrics module's
        source and the FLIP version."""
        identity = [
            key_a,
            key_b,
            (ROOT / "core" / "metrics.py").read_text(),
            importlib.metadata.version("flip-evaluator"),
        ]
        digest = _sha256(json.dumps(identity))
        return digest, None if self.folder is None else self.folder / f"figures-{digest}.json"

    def figures(self, key_a: str, key_b: str) -> dict | None:
        """The figures comparing renders key_a and key_b, as computed before (put_figures), or None. FLIP
        takes most of a cached sheet's time, so an unchanged sheet recomputes nothing. An entry is used only
        if it names that key (its `identity`) and holds numbers by name."""
        digest, path = self._figures_path(key_a, key_b)
        if path is None or not path.is_file():
            return None
        try:
            entry = json.loads(path.read_text())  # Python's json keeps inf (PSNR of equal images) as Infinity
            if not isinstance(entry, dict) or entry.get("identity") != digest:
                raise ValueError("not the entry of these two renders")
            figures = entry.get("figures")
            if not isinstance(figures, dict) or not figures or not all(map(_is_number, figures.values())):
                raise ValueError("its figures are not numbers by name")
            self.figure_hits += 1
            return figures
        except (OSError, ValueError) as err:
            self._damaged(path.name, err, "computing the figures again")
            return None

    def put_figures(self, key_a: str, key_b: str, figures: dict) -> None:
        digest, path = self._figures_path(key_a, key_b)
        if path is not None:
            self.folder.mkdir(parents=True, exist_ok=True)
            text = json.dumps({"identity": digest, "figures": figures})
            exr.replace_atomically(path, lambda tmp: tmp.write_text(text))

    def get(self, task: Task) -> Outcome | None:
        """The render of `task` from the cache, or None. Used only if it is the render its key names: a record
        of that key, and an EXR of the task's size in RGBA whose pixels are the ones the record's digest
        names. Anything else (another entry's file copied in, a hand-made one) is damaged."""
        key = task.key
        if self.folder is None or not (self.folder / f"{key}.json").is_file():
            return None
        try:
            record = json.loads((self.folder / f"{key}.json").read_text())
            with quiet(2):
                rgba = exr.read(self.folder / f"{key}.exr")
            _check_entry(task, record, rgba)
            return Outcome(rgba, record["scene"], record["seconds"], record["settings"], None, True)
        except (OSError, ValueError) as err:
            self._damaged(f"render {key[:16]}", err, "rendering it again")
            return None

    def put(self, key: str, task: Task, outcome: Outcome) -> None:
        if self.folder is None or outcome.error:
            return
        self.folder.mkdir(parents=True, exist_ok=True)
        record = {"key": key, "renderer": task.renderer, "options": dict(task.options), "scene": outcome.scene}
        record |= {"seconds": outcome.seconds, "settings": outcome.settings}
        record |= {"shape": list(outcome.rgba.shape), "pixels": pixel_digest(outcome.rgba)}
        text = json.dumps(record, indent=1)
        image = self.folder / f"{key}.exr"
        exr.commit_pair(image, lambda tmp: exr.write_exr(tmp, outcome.rgba), image.with_suffix(".json"), text)


def _is_number(value: object) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def pixel_digest(rgba: np.ndarray) -> str:
    """SHA-256 of a render's float32 pixels: the cache record names the exact pixels of its EXR."""
    return hashlib.sha256(np.ascontiguousarray(rgba, dtype=np.float32).tobytes()).hexdigest()


def _check_entry(task: Task, record: object, rgba: np.ndarray) -> None:
    """ValueError unless `record` and `rgba` are the cache entry of `task` (Cache.get)."""
    if not isinstance(record, dict):
        raise ValueError(f"its record is a JSON {type(record).__name__}, not an object")
    if record.get("key") != task.key:
        raise ValueError(f"its record is of key {str(record.get('key'))[:16]}, not of this one")
    if (record.get("renderer"), record.get("options")) != (task.renderer, dict(task.options)):
        raise ValueError("its record names another renderer or other options")
    for name in ("scene", "seconds", "settings"):
        if not isinstance(record.get(name), dict):
            raise ValueError(f"its record's {name!r} is not an object")
    width, height = task.scene["camera"]["resolution"]
    if rgba.shape != (height, width, 4) or record.get("shape") != [height, width, 4]:
        shown = " x ".join(map(str, rgba.shape))
        raise ValueError(f"its EXR is {shown}, the cell renders {height} x {width} x 4 (RGBA)")
    if record.get("pixels") != pixel_digest(rgba):
        raise ValueError("its EXR's pixels are not those its record names")


@contextlib.contextmanager
def quiet(fd: int = 1):
    """Silence a file descriptor so progress lines stay readable: 1, where Blender prints 'Saved: ...' per
    render; 2, where OpenEXR prints its own lines about a damaged file (OIIO hands back the message too)."""
    (sys.stdout if fd == 1 else sys.stderr).flush()
    saved = os.dup(fd)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), fd)
        yield
    finally:
        os.dup2(saved, fd)
        os.close(saved)


_startup: list[float] = []  # this process's Blender start-up, until its first cell reports it


def prepare_blender(threads: int = 0) -> None:
    """This process ready to render the Blender paths (renderers/registry.py prepare_blender), each render on
    `threads` threads (0: Blender's default). The time it took (importing bpy included) goes out with the
    next cell rendered here."""
    start = time.perf_counter()
    if registry.prepare_blender(threads):
        _startup.append(time.perf_counter() - start)


def render(task: Task) -> Outcome:
    """Run one cell; a failure comes back as an Outcome with its error, never as an exception."""
    start = time.perf_counter()
    try:
        with quiet():
            result = RENDERERS[task.renderer].run(Scene.from_dict(task.scene), **dict(task.options))
        rgba = np.ascontiguousarray(result.rgba, dtype=np.float32)
        outcome = Outcome(rgba, result.scene.to_dict(), dict(result.seconds), dict(result.settings))
    except Exception as err:  # the sheet shows it in the cell; one failing cell must not stop the others
        outcome = Outcome(None, error=one_line(err))
    outcome.wall = time.perf_counter() - start
    outcome.startup = _startup.pop() if _startup else None
    return outcome


def one_line(err: BaseException) -> str:
    text = " ".join(str(err).split())
    return f"{type(err).__name__}: {text}" if text else type(err).__name__


Progress = Callable[[int, int, int, Outcome, float | None], None]  # done, total, task index, outcome, ETA s


class Executor(Protocol):
    """What renders the cells (sheets/executors.py): the tasks still to render by key, their outcomes by
    key as each finishes, in any order."""

    name: str

    def render(self, tasks: dict[str, Task], needs_blender: bool) -> Iterator[tuple[str, Outcome]]: ...


def longest_first(task: Task) -> tuple:
    """A sort key that starts the cells likely to take longest first: a sheet's wall time is at least its
    longest cell's, and that cell, started last, would run alone on one worker while the others idle
    (measured: the deck's `whitted` Cycles cell, 200 s of its 275). Ray-traced renderers (those with a
    depth) first, then scenes with more mirrors and glass, then more objects, then the plan's order."""
    traced = "depth" in RENDERERS[task.renderer].options
    mirrors = sum(m.get("kr", 0.0) > 0 or m.get("kt", 0.0) > 0 for m in task.scene["materials"].values())
    return (not traced, -mirrors, -len(task.scene["objects"]))


def run(tasks: list[Task], executor: Executor, store: Cache, progress: Progress | None = None) -> list[Outcome]:
    """Every task's outcome, in order: cache hits first, then the rest rendered by `executor` (each distinct
    key once, the longest first), each written into the cache under its key here, as it comes back."""
    outcomes: list[Outcome | None] = [store.get(t) for t in tasks]
    total, done = len(tasks), 0

    def report(i: int, eta: float | None) -> None:
        nonlocal done
        done += 1
        if progress:
            progress(done, total, i, outcomes[i], eta)

    for i, outcome in enumerate(outcomes):
        if outcome is not None:
            report(i, None)
    pending: dict[str, list[int]] = {}
    for i, outcome in enumerate(outcomes):
        if outcome is None:
            pending.setdefault(tasks[i].key, []).append(i)
    start, rendered = time.perf_counter(), 0

    def settle(key: str, outcome: Outcome) -> None:
        nonlocal rendered
        rendered += 1
        store.put(key, tasks[pending[key][0]], outcome)
        eta = (time.perf_counter() - start) / rendered * (len(pending) - rendered)
        for i in pending[key]:
            outcomes[i] = outcome
            report(i, eta)

    needs_blender = any(RENDERERS[tasks[ix[0]].renderer].needs_blender for ix in pending.values())
    order = sorted(pending, key=lambda key: longest_first(tasks[pending[key][0]]))
    results = executor.render({key: tasks[pending[key][0]] for key in order}, needs_blender)
    try:
        with contextlib.closing(results):  # whatever stops the loop stops the executor's workers, at once
            for key, outcome in results:
                settle(key, outcome)
    except (KeyboardInterrupt, interrupt.Interrupted) as err:  # the executor has stopped its workers
        signum = getattr(err, "signum", signal.SIGINT)
        raise interrupt.Interrupted(signum, f"after {done} of {total} cells") from None
    return outcomes
