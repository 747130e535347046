"""Error figures between two renders of the same scene (no bpy).

All figures are over the pixels covered in either image (alpha > 0) and over the three colour channels.
"""

from __future__ import annotations

import math

import numpy as np

THRESHOLD = 0.016  # Blender's render tests: a pixel fails when it differs by more than this


def covered(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return (a[..., 3] > 0) | (b[..., 3] > 0)


def interior(mask: np.ndarray, band: int = 1) -> np.ndarray:
    """`mask` without the pixels within `band` steps (4-neighbourhood) of its border: away from silhouettes."""
    out = mask.copy()
    for _ in range(band):
        grown = out.copy()
        grown[1:] &= out[:-1]
        grown[:-1] &= out[1:]
        grown[:, 1:] &= out[:, :-1]
        grown[:, :-1] &= out[:, 1:]
        out = grown
    return out


def away_from_edges(*indices: np.ndarray, band: int = 1) -> np.ndarray:
    """Pixels that every labelling (object index per pixel, -1 for none) puts inside the same object,
    `band` pixels away from any silhouette or occlusion edge."""
    first = indices[0]
    same = np.all([ix == first for ix in indices], axis=0) & (first >= 0)
    out = np.zeros_like(same)
    for k in np.unique(first[same]):
        out |= interior(same & (first == k), band)
    return out


def errors(a: np.ndarray, b: np.ndarray, mask: np.ndarray | None = None) -> dict[str, float]:
    """max_abs, rmse, psnr (dB, peak 1; inf when equal), over_threshold (share of pixels), pixels."""
    mask = covered(a, b) if mask is None else mask
    d = np.abs(a[..., :3].astype(np.float64) - b[..., :3].astype(np.float64))[mask]
    if d.size == 0:
        return {"max_abs": 0.0, "rmse": 0.0, "psnr": math.inf, "over_threshold": 0.0, "pixels": 0}
    rmse = float(np.sqrt(np.mean(d * d)))
    return {
        "max_abs": float(d.max()),
        "rmse": rmse,
        "psnr": math.inf if rmse == 0.0 else 20.0 * math.log10(1.0 / rmse),
        "over_threshold": float(np.mean(d.max(axis=-1) > THRESHOLD)),
        "pixels": int(mask.sum()),
    }
