"""BRDF slices: a model's BRDF f over Rusinkiewicz's half/difference angles, the image slice Disney's BRDF
Explorer draws, and the signed difference of two models (no bpy; numpy only; docs/models.md derives it).

Rusinkiewicz (1998) names a pair L, V by the half vector H = (L + V) / |L + V| at (theta_h, phi_h) and the
difference vector D, L seen from a frame in which H is the pole, at (theta_d, phi_d): with N = z,
R_z(a), R_y(a) the rotations about z and y by a,

    L = R_z(phi_h) R_y(theta_h) D,  D = (sin td cos pd, sin td sin pd, cos td);  V = R_z(phi_h) R_y(theta_h) D'

D' = (-D_x, -D_y, D_z): V is L mirrored about H (phi_d + 180 degrees), so swapping L and V is phi_d + pi.
The image slice is phi_d = 90 degrees (phi_h = 0: every model here is isotropic), theta_h along x and
theta_d along y, each from 0 to 90 degrees. There L = (cos td sin th, sin td, cos td cos th) and V the same
with -sin td: N.L = N.V = cos td cos th > 0 at every pixel centre, so nothing in it is below the horizon;
at any other phi_d the pixels where L or V is are masked (NaN here, a grey checker in a picture).

A pixel's value is f itself, not f (N.L): a model's numpy gives the term factor pi f (N.L) for a unit
light (docs/conventions.md), through core/lobes.py's Lobe (its weight k_s, or 1), so f = value / (pi N.L).

Display: log10 f over DECADES decades below the top (a perceptual ramp from dark purple to yellow), so both
the peak and the tails show; a difference f_a - f_b on a signed diverging ramp (blue: a below b, red: a
above), symmetric log with a linear part below LINEAR of its own largest |f_a - f_b|.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .lobes import Lobe

DECADES = 6  # the log tone map spans top / 1e6 .. top
LINEAR = 10.0**-DECADES  # the signed map is linear below this share of its largest |difference|
PHI_D = 0.5 * math.pi  # the image slice's phi_d
# A viridis-like ramp (dark purple, blue, teal, green, yellow) for f, sRGB.
RAMP = np.array([[0.27, 0.00, 0.33], [0.23, 0.32, 0.55], [0.13, 0.57, 0.55], [0.37, 0.79, 0.38], [0.99, 0.91, 0.14]])
# A diverging ramp (blue, white, red) for f_a - f_b, sRGB.
SIGNED = np.array([[0.13, 0.40, 0.67], [0.57, 0.77, 0.87], [0.97, 0.97, 0.97], [0.96, 0.65, 0.51], [0.70, 0.09, 0.17]])
MASKED = (0.35, 0.45)  # the two greys of the checker that marks a pixel with L or V below the horizon
CHECKER = 4  # its squares' side, pixels


def _ry(theta, v):
    c, s = np.cos(theta)[..., None], np.sin(theta)[..., None]
    x, y, z = v[..., 0:1], v[..., 1:2], v[..., 2:3]
    return np.concatenate([c * x + s * z, y, c * z - s * x], axis=-1)


def _rz(phi, v):
    c, s = np.cos(phi)[..., None], np.sin(phi)[..., None]
    x, y, z = v[..., 0:1], v[..., 1:2], v[..., 2:3]
    return np.concatenate([c * x - s * y, s * x + c * y, z], axis=-1)


def directions(theta_h, theta_d, phi_d, phi_h=0.0) -> tuple[np.ndarray, np.ndarray]:
    """(L, V), each (..., 3), unit, in the local frame N = z, of the angles (radians, broadcast)."""
    theta_h, theta_d, phi_d, phi_h = np.broadcast_arrays(
        *(np.asarray(a, float) for a in (theta_h, theta_d, phi_d, phi_h))
    )
    st = np.sin(theta_d)
    D = np.stack([st * np.cos(phi_d), st * np.sin(phi_d), np.cos(theta_d)], axis=-1)
    mirrored = D * np.array([-1.0, -1.0, 1.0])
    return tuple(_rz(phi_h, _ry(theta_h, v)) for v in (D, mirrored))


def angles(L, V) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(theta_h, theta_d, phi_d, phi_h) of unit L, V (..., 3), radians: the inverse of `directions`, by
    atan2 throughout (an arccos near 1 would lose half the digits). L = -V has no half vector: refused."""
    L, V = np.broadcast_arrays(np.asarray(L, float), np.asarray(V, float))
    s = L + V
    length = np.linalg.norm(s, axis=-1, keepdims=True)
    if not np.all(length > 0.0):
        raise ValueError("L = -V has no half vector: its half/difference angles are undefined")
    H = s / length
    theta_h = np.arctan2(np.hypot(H[..., 0], H[..., 1]), H[..., 2])
    phi_h = np.arctan2(H[..., 1], H[..., 0])
    D = _ry(-theta_h, _rz(-phi_h, L))
    return theta_h, np.arctan2(np.hypot(D[..., 0], D[..., 1]), D[..., 2]), np.arctan2(D[..., 1], D[..., 0]), phi_h


def grid(size: int) -> tuple[np.ndarray, np.ndarray]:
    """The pixel centres' (theta_h, theta_d) of a size x size slice, (size, size) each: theta_h along a
    row (x), theta_d down the rows from 0 at row 0 (a picture puts row 0 at the bottom)."""
    t = (np.arange(size) + 0.5) * (0.5 * math.pi / size)
    return np.meshgrid(t, t, indexing="xy")


def brdf(lobe: Lobe, L, V) -> np.ndarray:
    """The lobe's f (its weight x the model's BRDF) at unit L, V (..., 3) about N = z, by the model's own
    numpy evaluation; NaN where L or V is not above the surface."""
    N = np.broadcast_to(np.array([0.0, 0.0, 1.0]), np.shape(L))
    visible = (L[..., 2] > 0.0) & (V[..., 2] > 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        f = lobe.value(N, L, V) / L[..., 2] / math.pi
    return np.where(visible, f, np.nan)


@dataclass(frozen=True)
class Slice:
    title: str
    values: np.ndarray  # (size, size): f, or f_a - f_b; row k at theta_d, column j at theta_h; NaN masked
    phi_d: float  # radians

    @property
    def peak(self) -> tuple[float, float, float]:
        """(largest |value|, its theta_h, its theta_d) in degrees."""
        a = np.abs(self.values)
        if not np.any(np.isfinite(a)):
            return 0.0, math.nan, math.nan
        k, j = np.unravel_index(np.nanargmax(a), a.shape)
        th, td = grid(len(a))
        return float(a[k, j]), math.degrees(th[k, j]), math.degrees(td[k, j])


def image_slice(lobe: Lobe, size: int = 90, phi_d: float = PHI_D) -> Slice:
    """The lobe's f over (theta_h, theta_d) at phi_d (radians): size x size pixels over [0, 90] degrees."""
    th, td = grid(size)
    return Slice(lobe.title, brdf(lobe, *directions(th, td, phi_d)), phi_d)


def difference(a: Slice, b: Slice) -> Slice:
    """f_a - f_b, pixel by pixel (masked where either is)."""
    if a.values.shape != b.values.shape or a.phi_d != b.phi_d:
        raise ValueError(f"slices {a.title!r} and {b.title!r} differ in size or phi_d: no difference")
    return Slice(f"{a.title} - {b.title}", a.values - b.values, a.phi_d)


def _ramp(ramp: np.ndarray, t: np.ndarray) -> np.ndarray:
    pos = np.clip(np.nan_to_num(t), 0.0, 1.0) * (len(ramp) - 1)  # NaN: a masked pixel, drawn over
    i = np.minimum(pos.astype(int), len(ramp) - 2)
    f = (pos - i)[..., None]
    return ramp[i] * (1 - f) + ramp[i + 1] * f


def log_level(values: np.ndarray, top: float) -> np.ndarray:
    """The log tone map's level in [0, 1]: log10(f / top) / DECADES + 1, clipped; 0 at and below top / 1e6."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.clip(np.log10(np.maximum(values, 0.0) / top) / DECADES + 1.0, 0.0, 1.0)


def signed_level(values: np.ndarray, top: float) -> np.ndarray:
    """The signed map's level in [-1, 1]: sign(d) log10(1 + |d| / s) / log10(1 + 1 / LINEAR), s = LINEAR top."""
    s = LINEAR * top
    return np.sign(values) * np.log10(1.0 + np.abs(values) / s) / math.log10(1.0 + 1.0 / LINEAR)


def scale_of(s: Slice) -> float:
    """The top of the slice's own scale: its largest |value| (1 where it has none, e.g. all zero)."""
    return s.peak[0] or 1.0


def colours(s: Slice, signed: bool, top: float | None = None) -> np.ndarray:
    """The slice in display sRGB (size, size, 3), row 0 at the top (theta_d = 90 degrees): the log map, or
    for `signed` the diverging map, on the scale `top` (default its own, scale_of); masked pixels a grey
    checker."""
    top = top or scale_of(s)
    v = s.values[::-1]
    rgb = _ramp(SIGNED, 0.5 * (signed_level(v, top) + 1.0)) if signed else _ramp(RAMP, log_level(v, top))
    y, x = np.indices(v.shape)
    grey = np.where(((y // CHECKER + x // CHECKER) % 2)[..., None] == 0, MASKED[0], MASKED[1])
    return np.where(np.isnan(v)[..., None], grey, rgb)


def bar(height: int, width: int, signed: bool) -> np.ndarray:
    """The colour bar beside a slice (height, width, 3), the top of the scale at the top, a tick (a dark line
    across) at each decade: of f for the log map, of |d| on either side of 0 for the signed map."""
    level = np.linspace(1.0, 0.0, height)
    rgb = np.repeat(_ramp(SIGNED if signed else RAMP, level)[:, None, :], width, axis=1)
    if signed:
        ticks = [
            0.5 * (1.0 + sign * signed_level(np.array(10.0**-k), 1.0)) for k in range(DECADES + 1) for sign in (1, -1)
        ]
        ticks.append(0.5)
    else:
        ticks = [1.0 - k / DECADES for k in range(DECADES + 1)]
    for t in ticks:
        rgb[round((1.0 - t) * (height - 1)), : width // 2] = 0.1
    return rgb


def picture(s: Slice, size: tuple[int, int], signed: bool = False) -> np.ndarray:
    """The slice and its colour bar in a cell of `size` (W, H) pixels, sRGB (H, W, 3): the square slice at the
    left (theta_h to the right, theta_d up), the bar at the right; the cell's text states the scale."""
    w, h = size
    gap, bar_w = max(2, w // 40), max(6, w // 16)
    side = min(h, w - gap - bar_w)
    if side < 8:
        raise ValueError(f"a slice picture needs at least 8 pixels a side, got a cell of {w} x {h}")
    source = np.clip((np.arange(side) + 0.5) * len(s.values) / side, 0, len(s.values) - 1).astype(int)
    resampled = Slice(s.title, s.values[np.ix_(source, source)], s.phi_d)
    out = np.full((h, w, 3), 0.13)  # the sheets' background
    y0 = (h - side) // 2
    out[y0 : y0 + side, :side] = colours(resampled, signed, scale_of(s))  # s's scale: its peak may fall between
    out[y0 : y0 + side, side + gap : side + gap + bar_w] = bar(side, bar_w, signed)
    return out


def scale_text(top: float, signed: bool) -> str:
    """The cell's line that states the scale of its picture."""
    if signed:
        return f"f_a - f_b: +/-{top:.3g}, symlog, tick per decade"
    return f"log10 f: {top * 10.0**-DECADES:.3g} .. {top:.3g}, tick per decade"
