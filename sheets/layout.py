"""Comparison sheets: a grid of labelled renders and difference maps, as PNG for people and EXR for numbers.

No bpy. `compose` lays out rows of `Cell`s (a render, a difference of two renders, a picture such as a
lobe plot, or a failure) with row titles on the left, a colour bar and a footer; `save` writes the PNG,
the EXR, the JSON record and the CSV table of one sheet.

The PNG shows renders as linear values clipped to [0, 1], sRGB-encoded (the sRGB transfer function, no
view transform or look), composited over grey; differences are a heat map of the largest channel of
|A - B| on a log10 scale from 1e-7 (black) to 1 (white). The scale is logarithmic because the errors a
sheet shows span six decades: float rounding in the node path (1e-7 to 1e-5), tessellation (1e-4 to
1e-3), silhouettes and ray-traced effects (1e-2 to 1); Blender's linear |A - B| x 16 would show
everything below 1e-3 as black. The EXR holds the same grid without text: renders as their linear RGBA,
and in difference cells the per-channel |A - B| in RGB (alpha 1), so every figure can be recomputed;
pictures (drawn in sRGB already) are shown as they are, and stand in the EXR linearised.
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
import math
import os
import signal
import threading
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import OpenImageIO as oiio

from ..core import exr
from ..core.metrics import THRESHOLD

try:
    import fcntl
except ImportError:  # Windows: each file is still replaced atomically, but the set of four is not locked
    fcntl = None

LOG_RANGE = (-7.0, 0.0)  # the heat map spans |A - B| = 1e-7 (black) to 1 (white), logarithmically
BACKGROUND = 0.13
TEXT = (0.93, 0.93, 0.93)
DIM = (0.62, 0.62, 0.62)
FAIL = (1.0, 0.35, 0.3)
FONT = 15
LINE = 19
PAD = 10
MIN_WIDTH = 640  # room for the colour bar and its caption, however small the renders

# An inferno-like ramp: black, purple, red, orange, pale yellow.
HEAT = np.array([[0.0, 0.0, 0.02], [0.34, 0.06, 0.43], [0.73, 0.21, 0.33], [0.98, 0.55, 0.04], [0.99, 1.0, 0.64]])

PNG_TRANSFORM = (
    "PNG: renders are linear values clipped to [0, 1] and sRGB-encoded (sRGB transfer function, no view "
    "transform), over grey; differences: the heat map above. EXR: the same grid in linear float, no text."
)


@dataclass
class Cell:
    lines: list[str]  # label above the image
    rgba: np.ndarray | None = None  # a render, linear RGBA
    diff: tuple[np.ndarray, np.ndarray] | None = None  # two renders; shown as the heat map of |A - B|
    picture: np.ndarray | None = None  # a picture already in display sRGB (H, W, 3), shown as it is
    notes: list[str] = field(default_factory=list)  # figures printed under the image
    error: str | None = None  # a cell that failed: the message is shown instead of an image
    widest: str = ""  # a line as wide as any this cell may print, so the layout never depends on, say, a time


@dataclass
class Composed:
    display: np.ndarray  # (H, W, 3) float, sRGB-encoded, text drawn
    linear: np.ndarray  # (H, W, 4) float32, the same grid's values, no text
    images: dict[tuple[int, int], tuple[int, int, int, int]]  # (row, column) -> image box x, y, w, h
    labels: dict[tuple[int, int], tuple[int, int, int, int]]  # (row, column) -> box of its label lines
    texts: list[tuple[str, tuple[int, int, int, int]]]  # every string drawn and its ink box x0, y0, x1, y1


def srgb(linear: np.ndarray) -> np.ndarray:
    """The sRGB transfer function on [0, 1] (values outside are clamped first)."""
    x = np.clip(linear, 0.0, 1.0)
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1 / 2.4) - 0.055)


def linear_of(display: np.ndarray) -> np.ndarray:
    """The inverse of `srgb`: display values in [0, 1] back to linear."""
    x = np.clip(display, 0.0, 1.0)
    return np.where(x <= 0.04045, x / 12.92, np.power((x + 0.055) / 1.055, 2.4))


def _size(cell: Cell) -> tuple[int, int]:
    for image in (cell.rgba, cell.picture, cell.diff[0] if cell.diff else None):
        if image is not None:
            return image.shape[:2]
    raise ValueError("a cell without an image, a difference or a picture must carry its error")


def heat(value: np.ndarray) -> np.ndarray:
    """Display colours of |A - B| on the log scale LOG_RANGE; exact zero is black."""
    lo, hi = LOG_RANGE
    with np.errstate(divide="ignore"):
        t = np.clip((np.log10(value) - lo) / (hi - lo), 0.0, 1.0)
    t = np.where(value > 0, t, 0.0)
    pos = t * (len(HEAT) - 1)
    i = np.minimum(pos.astype(int), len(HEAT) - 2)
    f = (pos - i)[..., None]
    return HEAT[i] * (1 - f) + HEAT[i + 1] * f


def difference(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(per-channel |A - B| (H, W, 3), covered mask): zero where neither image is covered."""
    covered = (a[..., 3] > 0) | (b[..., 3] > 0)
    d = np.abs(a[..., :3].astype(np.float64) - b[..., :3].astype(np.float64))
    return np.where(covered[..., None], d, 0.0), covered


def figure_lines(m: dict) -> list[str]:
    """The figures printed under a difference map (metrics.compare's keys)."""
    psnr = "inf" if m["psnr"] is None or math.isinf(m["psnr"]) else f"{m['psnr']:.1f}"
    return [
        f"max {m['max_abs']:.2e}  rmse {m['rmse']:.2e}",
        f"psnr {psnr} dB  >{THRESHOLD}: {m['over_threshold']:.2%}",
        f"FLIP {m['flip']:.4f}  max 1px in {m['max_abs_inner']:.1e}",
    ]


def footer(blender: str, date: str, command: str) -> list[str]:
    """The standard footer: how the PNG was encoded, the Blender version, the date, the rebuild command."""
    return [PNG_TRANSFORM, f"Blender {blender}, {date}.", f"Rebuild: {command}"]


def text_width(text: str) -> int:
    return oiio.ImageBufAlgo.text_size(text, FONT).xend if text else 0


def compose(
    rows: list[list[Cell]],
    title: str,
    footer_lines: list[str],
    row_titles: list[str] | None = None,
) -> Composed:
    """Lay the cells out, row titles on the left: each column as wide as its widest image or text line."""
    sizes = [_size(c) for row in rows for c in row if not c.error]
    ch, cw = (max(s[0] for s in sizes), max(s[1] for s in sizes)) if sizes else (64, 64)
    ncols = max(len(r) for r in rows)
    widths = [cw] * ncols
    for row in rows:
        for c, cell in enumerate(row):
            widths[c] = max([widths[c], *(text_width(t) for t in [*cell.lines, *cell.notes, cell.widest])])
    label_h = LINE * max(len(c.lines) for row in rows for c in row) + 4
    note_h = LINE * max((len(c.notes) for row in rows for c in row), default=0)
    left = PAD + (max(text_width(t) for t in row_titles) + PAD if row_titles else 0)
    xs = [left + sum(widths[:c]) + PAD * c for c in range(ncols)]
    cell_h = label_h + ch + note_h + PAD
    top = PAD + LINE * 2
    width = max(xs[-1] + widths[-1] + PAD, MIN_WIDTH)
    foot = [line for text in footer_lines for line in _wrap(text, width - 2 * PAD)]
    bar_h = 3 * LINE + 14
    height = top + len(rows) * cell_h + bar_h + LINE * len(foot) + PAD
    # float32 canvases: what the PNG and the EXR are written from, each value rounded once as before
    display = np.full((height, width, 3), BACKGROUND, np.float32)
    linear = np.zeros((height, width, 4), np.float32)
    texts: list[tuple[int, int, str, tuple]] = [(PAD, PAD + FONT, title, TEXT)]
    images, labels = {}, {}
    for r, row in enumerate(rows):
        y0 = top + r * cell_h
        if row_titles:
            texts.append((PAD, y0 + label_h + ch // 2, row_titles[r], TEXT))
        for c, cell in enumerate(row):
            x0 = xs[c]
            texts += [(x0, y0 + LINE * (k + 1) - 4, line, TEXT) for k, line in enumerate(cell.lines)]
            labels[r, c] = (x0, y0, widths[c], label_h)
            yi = y0 + label_h
            if cell.error:
                lines = _wrap("FAILED: " + cell.error, widths[c])[: (ch + note_h) // LINE]
                texts += [(x0, yi + LINE * (k + 1) - 4, line, FAIL) for k, line in enumerate(lines)]
                continue
            if cell.rgba is not None:
                img = cell.rgba.astype(np.float64)
                h, w = img.shape[:2]
                alpha = img[..., 3:4]
                display[yi : yi + h, x0 : x0 + w] = srgb(img[..., :3]) * alpha + BACKGROUND * (1 - alpha)
                linear[yi : yi + h, x0 : x0 + w] = img
            elif cell.picture is not None:
                h, w = cell.picture.shape[:2]
                display[yi : yi + h, x0 : x0 + w] = cell.picture
                linear[yi : yi + h, x0 : x0 + w, :3] = linear_of(cell.picture)
                linear[yi : yi + h, x0 : x0 + w, 3] = 1.0
            else:
                d, covered = difference(*cell.diff)
                h, w = covered.shape
                display[yi : yi + h, x0 : x0 + w] = np.where(covered[..., None], heat(d.max(axis=-1)), BACKGROUND)
                linear[yi : yi + h, x0 : x0 + w, :3] = d
                linear[yi : yi + h, x0 : x0 + w, 3] = 1.0
            images[r, c] = (x0, yi, w, h)
            texts += [(x0, yi + ch + LINE * (k + 1) - 4, line, TEXT) for k, line in enumerate(cell.notes)]
    ybar = top + len(rows) * cell_h
    _colour_bar(display, left, ybar, min(width - left - PAD, 420), texts)
    texts += [(PAD, ybar + bar_h + LINE * (k + 1) - 4, line, DIM) for k, line in enumerate(foot)]
    drawn = [(t, _ink_box(x, y, t)) for x, y, t, _ in texts if t]
    return Composed(_draw_text(display, texts), linear, images, labels, drawn)


def _colour_bar(display, x0: int, y0: int, width: int, texts) -> None:
    lo, hi = LOG_RANGE
    values = 10.0 ** np.linspace(lo, hi, width)
    display[y0 + 4 : y0 + 18, x0 : x0 + width] = heat(values)[None, :, :]
    for e in range(int(lo), int(hi) + 1):
        x = x0 + int((e - lo) / (hi - lo) * (width - 1))
        display[y0 + 18 : y0 + 22, x] = TEXT
        texts.append((max(x - 12, 0), y0 + 18 + LINE, f"1e{e}", TEXT))
    # Blender's render tests fail a pixel above THRESHOLD: mark it on the scale.
    x = x0 + int((math.log10(THRESHOLD) - lo) / (hi - lo) * (width - 1))
    display[y0 : y0 + 22, x] = FAIL
    caption = f"|A - B|, largest channel, log10 scale (red mark: {THRESHOLD}); equal: black; no object: grey"
    texts.append((x0, y0 + 18 + 2 * LINE, caption, DIM))


def _wrap(text: str, width_px: int) -> list[str]:
    """Greedy word wrap to `width_px`; a word wider than the line is cut."""
    lines, line = [], ""
    for word in text.split(" "):
        while text_width(word) > width_px and len(word) > 1:
            cut = max(k for k in range(1, len(word)) if text_width(word[:k]) <= width_px or k == 1)
            if line:
                lines.append(line)
                line = ""
            lines.append(word[:cut])
            word = word[cut:]
        candidate = f"{line} {word}" if line else word
        if text_width(candidate) <= width_px:
            line = candidate
        else:
            lines.append(line)
            line = word
    return [*lines, line] if line else lines


def _ink_box(x: int, y: int, text: str) -> tuple[int, int, int, int]:
    roi = oiio.ImageBufAlgo.text_size(text, FONT)
    return (x + roi.xbegin, y + roi.ybegin, x + roi.xend, y + roi.yend)


def _draw_text(display: np.ndarray, texts) -> np.ndarray:
    h, w, _ = display.shape
    buf = oiio.ImageBuf(oiio.ImageSpec(w, h, 3, oiio.FLOAT))
    buf.set_pixels(oiio.ROI(0, w, 0, h, 0, 1, 0, 3), display)
    for x, y, text, colour in texts:
        # An OpenImageIO built without FreeType (Blender's bundled one) cannot draw: say so, not a mute sheet.
        if not oiio.ImageBufAlgo.render_text(buf, int(x), int(y), text, FONT, "", colour):
            raise OSError(f"cannot draw the sheet's text with this OpenImageIO: {buf.geterror() or oiio.geterror()}")
    return buf.get_pixels(oiio.FLOAT).reshape(h, w, 3)


def write_png(display: np.ndarray, path: Path) -> None:
    """The display image as 8-bit PNG at `path` itself (save writes it under a temporary name)."""
    h, w, _ = display.shape
    buf = oiio.ImageBuf(oiio.ImageSpec(w, h, 3, oiio.UINT8))
    buf.set_pixels(oiio.ROI(0, w, 0, h, 0, 1, 0, 3), np.clip(display, 0, 1).astype(np.float32, copy=False))
    if not buf.write(str(path)):
        raise OSError(f"cannot write {path}: {buf.geterror()}")


def json_safe(value):
    """`value` with every non-finite float as None, so the JSON is strict (PSNR of equal images is null)."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: json_safe(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [json_safe(v) for v in value]
    return value


def csv_text(table: list[dict], command: str) -> str:
    """One line per figure record; the first line, a comment, is the command that rebuilds the sheet."""
    columns = list(dict.fromkeys(k for row in table for k in row))
    out = io.StringIO()
    out.write(f"# rebuild: {command}\n")
    writer = csv.DictWriter(out, columns, lineterminator="\n")
    writer.writeheader()
    writer.writerows({k: "" if v is None else v for k, v in row.items()} for row in table)
    return out.getvalue()


def save(composed: Composed, stem: Path, record: dict, table: list[dict]) -> dict[str, Path]:
    """Write STEM.png, STEM.exr, STEM.json (`record`) and STEM.csv (`table`) as one set: each under a
    temporary name first (core.exr's; the four at once, in threads), then the four renamed into place
    holding a lock on the folder, with SIGINT and SIGTERM held until the last, so two sheets saving one
    STEM at once, or an interrupt, leave the four files of one run, never a mix."""
    stem = Path(stem)
    text = json.dumps(json_safe(record), indent=1, allow_nan=False) + "\n"
    table_text = csv_text(table, record.get("command", ""))
    writes = {
        "png": lambda tmp: write_png(composed.display, tmp),
        "exr": lambda tmp: exr.write_exr(tmp, composed.linear),
        "json": lambda tmp: tmp.write_text(text),
        "csv": lambda tmp: tmp.write_text(table_text),
    }
    paths = {ext: stem.with_name(f"{stem.name}.{ext}") for ext in writes}
    temporaries = {ext: stem.with_name(f".{stem.name}.partial-{os.getpid()}.{ext}") for ext in writes}
    exr.remove_stale_temporaries(stem.parent)
    try:
        # side by side: OpenImageIO lets the GIL go while it encodes; leaving the block waits for every write
        with ThreadPoolExecutor(len(writes)) as pool:
            for future in [pool.submit(write, temporaries[ext]) for ext, write in writes.items()]:
                future.result()
        with _folder_locked(stem.parent), _signals_deferred():
            for ext in writes:
                os.replace(temporaries[ext], paths[ext])
    finally:
        for tmp in temporaries.values():
            tmp.unlink(missing_ok=True)
    return paths


@contextlib.contextmanager
def _folder_locked(folder: Path):
    """An exclusive flock on the folder itself (no lock file left behind), between processes."""
    if fcntl is None:
        yield
        return
    fd = os.open(folder, os.O_RDONLY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)  # releases the lock


@contextlib.contextmanager
def _signals_deferred():
    """SIGINT and SIGTERM that arrive in the block are delivered at its end. Python runs its handlers on the
    main thread, whichever thread the signal lands on, so this holds them there; elsewhere it does nothing."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught = []
    held = (signal.SIGINT, signal.SIGTERM)
    saved = {sig: signal.signal(sig, lambda signum, _: caught.append(signum)) for sig in held}
    try:
        yield
    finally:
        for sig, handler in saved.items():
            signal.signal(sig, handler)
        for sig in caught:
            signal.raise_signal(sig)
