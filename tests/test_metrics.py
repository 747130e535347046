"""The sheet's figures against closed forms on hand-made images (no bpy)."""

import math

import flip_evaluator
import numpy as np
import pytest

from illumination_lab.core import metrics

H, W = 16, 24


def image(value=0.5, covered=None) -> np.ndarray:
    """An RGBA image of one grey level; `covered` (a mask) sets alpha, default everywhere."""
    rgba = np.full((H, W, 4), value, np.float32)
    rgba[..., 3] = 1.0 if covered is None else covered
    return rgba


def disc() -> np.ndarray:
    yy, xx = np.mgrid[:H, :W]
    return (yy - H / 2 + 0.5) ** 2 + (xx - W / 2 + 0.5) ** 2 < 6.5**2


def test_identical_images_have_no_error_infinite_psnr_and_zero_flip():
    a = image(covered=disc())
    m = metrics.compare(a, a.copy())
    assert m == {
        "max_abs": 0.0,
        "rmse": 0.0,
        "psnr": math.inf,
        "over_threshold": 0.0,
        "pixels": int(disc().sum()),
        "max_abs_inner": 0.0,
        "flip": 0.0,
    }


@pytest.mark.parametrize(("offset", "over"), [(2.0**-5, 1.0), (2.0**-6, 0.0)])  # 0.03125 > 0.016 > 0.015625
def test_constant_offset(offset, over):
    """Every covered channel off by c: max = rmse = c, psnr = -20 log10 c, all or none over 0.016."""
    mask = disc()
    a, b = image(0.5, mask), image(0.5 + offset, mask)
    m = metrics.errors(a, b)
    assert m["max_abs"] == offset and m["rmse"] == offset
    assert m["psnr"] == pytest.approx(-20 * math.log10(offset), rel=1e-12)
    assert m["over_threshold"] == over and m["pixels"] == mask.sum()


def test_one_pixel_one_channel_changed():
    """delta on one channel of one of N pixels: rmse = delta / sqrt(3N), share over 0.016 = 1/N."""
    a = image(0.25)
    b = a.copy()
    delta = 0.125
    b[5, 7, 1] += delta
    n = H * W
    m = metrics.errors(a, b)
    assert m["max_abs"] == delta
    assert m["rmse"] == pytest.approx(delta / math.sqrt(3 * n), rel=1e-12)
    assert m["psnr"] == pytest.approx(20 * math.log10(math.sqrt(3 * n) / delta), rel=1e-12)
    assert m["over_threshold"] == 1 / n


def test_only_covered_pixels_count():
    """Pixels uncovered in both images are left out, whatever their colour."""
    mask = disc()
    a, b = image(0.5, mask), image(0.5, mask)
    b[~mask, :3] = 0.9
    assert metrics.errors(a, b)["max_abs"] == 0.0 and metrics.errors(a, b)["pixels"] == mask.sum()
    b[mask.nonzero()[0][0], mask.nonzero()[1][0], 0] = 0.75  # now one covered pixel differs by 0.25
    m = metrics.errors(a, b)
    assert m["max_abs"] == 0.25 and m["over_threshold"] == 1 / mask.sum()


def test_max_inner_leaves_out_the_outline():
    """A change on the outline counts in max_abs, not in max_abs_inner; one inside counts in both."""
    mask = disc()
    a = image(0.5, mask)
    edge = np.argwhere(mask & ~metrics.interior(mask))[0]
    b = a.copy()
    b[edge[0], edge[1], 0] = 0.0
    m = metrics.compare(a, b)
    assert m["max_abs"] == 0.5 and m["max_abs_inner"] == 0.0
    b[H // 2, W // 2, 2] = 0.25
    assert metrics.compare(a, b)["max_abs_inner"] == 0.25


def test_flip_is_flips_own_mean_on_a_full_frame_and_grows_with_the_error():
    rng = np.random.default_rng(3)
    a = image()
    a[..., :3] = rng.random((H, W, 3))
    small, large = a.copy(), a.copy()
    small[..., :3] = np.clip(a[..., :3] + 0.02, 0, 1)
    large[..., :3] = np.clip(a[..., :3] + 0.2, 0, 1)
    _, mean, _ = flip_evaluator.evaluate(
        a[..., :3].copy(), small[..., :3].copy(), "LDR", inputsRGB=False, applyMagma=False
    )
    assert metrics.flip(a, small) == pytest.approx(mean, rel=1e-6)
    assert 0.0 < metrics.flip(a, small) < metrics.flip(a, large) <= 1.0
