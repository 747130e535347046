"""Error figures between two renders of the same scene (no bpy).

All figures are over the pixels covered in either image (alpha > 0) and over the three colour channels.
`compare` adds what a comparison sheet prints: the largest error one pixel in from the outlines and
NVIDIA's FLIP, a perceptual difference (the `flip-evaluator` package; imported only when asked for, so
the add-on inside Blender never needs it).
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


def flip(a: np.ndarray, b: np.ndarray, mask: np.ndarray | None = None) -> float:
    """Mean LDR-FLIP of b against a over `mask` (default: covered): 0 for identical images, at most 1.

    Both are taken as linear RGB clipped to [0, 1], which is what the sheet's PNG shows (before its sRGB
    encoding), seen by FLIP's default observer (67 pixels per degree: a 0.7 m wide 4K monitor at 0.7 m).
    The per-pixel FLIP map is averaged in float64 over the mask, not over the whole frame.
    """
    import flip_evaluator

    mask = covered(a, b) if mask is None else mask
    if not mask.any():
        return 0.0
    ref, test = (np.ascontiguousarray(np.clip(x[..., :3], 0.0, 1.0), dtype=np.float32) for x in (a, b))
    error_map, _, _ = flip_evaluator.evaluate(ref, test, "LDR", inputsRGB=False, applyMagma=False)
    return float(np.asarray(error_map, np.float64)[..., 0][mask].mean())


def compare(a: np.ndarray, b: np.ndarray) -> dict[str, float]:
    """Every figure a sheet prints for |a - b|: `errors` over the covered pixels, plus `max_abs_inner`
    (the largest error over pixels covered in both, one pixel in from either outline: shading, not
    silhouettes) and `flip`."""
    inner = interior(a[..., 3] > 0) & interior(b[..., 3] > 0)
    d = np.abs(a[..., :3].astype(np.float64) - b[..., :3].astype(np.float64))[inner]
    return {**errors(a, b), "max_abs_inner": float(d.max()) if d.size else 0.0, "flip": flip(a, b)}
