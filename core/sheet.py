"""Comparison sheets: a grid of labelled renders and difference maps, as PNG for people and EXR for numbers.

No bpy. The PNG shows renders through the sRGB transfer function and differences as a log-scale heat
map with a colour bar; the EXR holds the same grid with the renders' linear values and, in difference
cells, the raw |A - B| (largest channel), so every number can be read back exactly.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import OpenImageIO as oiio

from . import exr

LOG_RANGE = (-7.0, -1.0)  # the heat map spans |A - B| = 1e-7 (black) to 1e-1 (white), logarithmically
BACKGROUND = 0.13
TEXT = (0.93, 0.93, 0.93)
FAIL = (1.0, 0.35, 0.3)
FONT = 15
LINE = 19
PAD = 10

# An inferno-like ramp: black, purple, red, orange, pale yellow.
HEAT = np.array([[0.0, 0.0, 0.02], [0.34, 0.06, 0.43], [0.73, 0.21, 0.33], [0.98, 0.55, 0.04], [0.99, 1.0, 0.64]])


@dataclass
class Cell:
    lines: list[str]  # label above the image
    rgba: np.ndarray | None = None  # a render, linear RGBA
    diff: tuple[np.ndarray, np.ndarray] | None = None  # two renders; shown as the heat map of |A - B|
    notes: list[str] = field(default_factory=list)  # figures printed under the image
    error: str | None = None  # a cell that failed: the message is shown instead of an image


def srgb(linear: np.ndarray) -> np.ndarray:
    """The sRGB transfer function on [0, 1] (values outside are clamped first)."""
    x = np.clip(linear, 0.0, 1.0)
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1 / 2.4) - 0.055)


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


def abs_diff(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Per pixel, the largest channel of |A - B| over pixels covered by either image."""
    d = np.abs(a[..., :3].astype(np.float64) - b[..., :3].astype(np.float64)).max(axis=-1)
    return np.where((a[..., 3] > 0) | (b[..., 3] > 0), d, 0.0)


def compose(rows: list[list[Cell]], title: str, footer: list[str], row_titles: list[str] | None = None):
    """Lay the cells out; return (display sRGB float (H, W, 3), linear float (H, W, 4))."""
    sizes = [
        c.rgba.shape[:2] if c.rgba is not None else c.diff[0].shape[:2] for row in rows for c in row if not c.error
    ]
    ch, cw = (max(s[0] for s in sizes), max(s[1] for s in sizes)) if sizes else (64, 64)
    label_h = LINE * max(len(c.lines) for row in rows for c in row) + 4
    note_h = LINE * max((len(c.notes) for row in rows for c in row), default=0)
    left = PAD + (max(len(t) for t in row_titles) * 8 + PAD if row_titles else 0)
    ncols = max(len(r) for r in rows)
    cell_h = label_h + ch + note_h + PAD
    top = PAD + LINE * 2
    bar_h = 2 * LINE + 14
    width = left + ncols * (cw + PAD)
    height = top + len(rows) * cell_h + bar_h + LINE * len(footer) + PAD
    display = np.full((height, width, 3), BACKGROUND)
    linear = np.zeros((height, width, 4))
    texts: list[tuple[int, int, str, tuple]] = [(PAD, PAD + FONT, title, TEXT)]
    for r, row in enumerate(rows):
        y0 = top + r * cell_h
        if row_titles:
            texts.append((PAD, y0 + label_h + ch // 2, row_titles[r], TEXT))
        for c, cell in enumerate(row):
            x0 = left + c * (cw + PAD)
            texts += [(x0, y0 + LINE * (k + 1) - 4, line, TEXT) for k, line in enumerate(cell.lines)]
            yi = y0 + label_h
            if cell.error:
                texts += [
                    (x0, yi + LINE * (k + 1), line, FAIL) for k, line in enumerate(_wrap("FAILED: " + cell.error, cw))
                ]
                continue
            if cell.rgba is not None:
                img = cell.rgba.astype(np.float64)
                h, w = img.shape[:2]
                alpha = img[..., 3:4]
                display[yi : yi + h, x0 : x0 + w] = srgb(img[..., :3]) * alpha + BACKGROUND * (1 - alpha)
                linear[yi : yi + h, x0 : x0 + w] = img
            else:
                d = abs_diff(*cell.diff)
                h, w = d.shape
                display[yi : yi + h, x0 : x0 + w] = heat(d)
                linear[yi : yi + h, x0 : x0 + w, 0] = d
                linear[yi : yi + h, x0 : x0 + w, 3] = 1.0
            texts += [(x0, yi + ch + LINE * (k + 1) - 4, line, TEXT) for k, line in enumerate(cell.notes)]
    ybar = top + len(rows) * cell_h
    _colour_bar(display, left, ybar, min(width - left - PAD, 420), texts)
    texts += [(PAD, ybar + bar_h + LINE * (k + 1) - 4, line, TEXT) for k, line in enumerate(footer)]
    return _draw_text(display, texts), linear.astype(np.float32)


def _colour_bar(display, x0: int, y0: int, width: int, texts) -> None:
    lo, hi = LOG_RANGE
    values = 10.0 ** np.linspace(lo, hi, width)
    display[y0 + 4 : y0 + 18, x0 : x0 + width] = heat(values)[None, :, :]
    for e in range(int(lo), int(hi) + 1):
        x = x0 + int((e - lo) / (hi - lo) * (width - 1))
        texts.append((max(x - 12, 0), y0 + 18 + LINE, f"1e{e}", TEXT))
    texts.append((x0 + width + PAD, y0 + 17, "|A - B|, largest channel, log scale", TEXT))


def _wrap(text: str, width_px: int) -> list[str]:
    per_line = max(width_px // 8, 10)
    return [text[i : i + per_line] for i in range(0, len(text), per_line)][:6]


def _draw_text(display: np.ndarray, texts) -> np.ndarray:
    h, w, _ = display.shape
    buf = oiio.ImageBuf(oiio.ImageSpec(w, h, 3, oiio.FLOAT))
    buf.set_pixels(oiio.ROI(0, w, 0, h, 0, 1, 0, 3), display.astype(np.float32))
    for x, y, text, colour in texts:
        oiio.ImageBufAlgo.render_text(buf, int(x), int(y), text, FONT, "", colour)
    return buf.get_pixels(oiio.FLOAT).reshape(h, w, 3)


def save(display: np.ndarray, linear: np.ndarray, png: Path, exr_path: Path | None = None) -> None:
    """Write the PNG (8-bit sRGB) and, if asked, the linear EXR, each atomically."""
    h, w, _ = display.shape

    def write_png(tmp: Path) -> None:
        buf = oiio.ImageBuf(oiio.ImageSpec(w, h, 3, oiio.UINT8))
        buf.set_pixels(oiio.ROI(0, w, 0, h, 0, 1, 0, 3), np.clip(display, 0, 1).astype(np.float32))
        if not buf.write(str(tmp)):
            raise OSError(f"cannot write {tmp}: {buf.geterror()}")

    exr.replace_atomically(Path(png), write_png)
    if exr_path is not None:
        exr.write(exr_path, linear)
