"""Lobe plots: a reflection model's term factor pi f (N.L) (docs/conventions.md; the slides' Phong and
Blinn-Phong as the slides write them) over directions, for several models overlaid (no bpy; matplotlib is
imported inside the plotting functions, so the rest runs without it).

One direction is held and the other swept over the hemisphere above the surface: `over="view"` holds the
light L and sweeps the viewer V (the lobe of light reflected from L, what BRDF Explorer draws), `over=
"light"` holds V and sweeps L (what one pixel sees as its light moves). The frame is the surface's tangent
frame at the point: N up, T along the held direction's projection on the tangent plane (the plane of
incidence is T-N), B = N x T. A lobe's value is the model's own numpy evaluation on those directions,
times the term's colour (k_s O_s, or 1 for the bare factor): nothing here recomputes a model.

- `polar`: the values in the plane of incidence, at angles a in [-90, 90] degrees from N, positive towards
  T (the held direction's side): direction sin(a) T + cos(a) N. A held light at incidence theta_i sits at
  a = +theta_i, its mirror direction at -theta_i.
- `hemisphere`: the values on a (theta, phi) grid over the hemisphere, phi from T towards B.
- `mesh`: a closed surface of radius value x scale in each direction of the hemisphere, in tangent-frame
  coordinates (x = T, y = B, z = N), its rim joined to the origin: the Blender lobe object's mesh.
- `figure`, `save`, `picture`: the polar plot (values, and each lobe scaled to its own peak) and the 3D
  lobe as a matplotlib figure, a PNG file or an sRGB array (a sheet's picture cell).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import reflection
from .exr import replace_atomically
from .reflection import MODELS, TERMS
from .reflection.directions import Directions

OVER = ("view", "light")
# One colour per registered model, fixed, so a model looks the same in every plot and lobe object.
PALETTE = (
    (0.12, 0.47, 0.71),
    (1.00, 0.50, 0.05),
    (0.17, 0.63, 0.17),
    (0.84, 0.15, 0.16),
    (0.58, 0.40, 0.74),
    (0.55, 0.34, 0.29),
    (0.89, 0.47, 0.76),
    (0.00, 0.55, 0.45),
    (0.74, 0.74, 0.13),
    (0.09, 0.75, 0.81),
)


def colour_of(model: str) -> tuple[float, float, float]:
    """The model's plot colour (sRGB): its place in the registry, round the palette."""
    return PALETTE[list(MODELS).index(model) % len(PALETTE)]


@dataclass(frozen=True)
class Lobe:
    """One model at its parameters; `weight` is the term's colour weight (k_s, or 1 for the bare factor)."""

    model: str
    params: dict = field(default_factory=dict)
    weight: float = 1.0
    label: str = ""

    @property
    def title(self) -> str:
        return self.label or MODELS[self.model].title

    def value(self, N, L, V) -> np.ndarray:
        """weight x pi f (N.L) for unit N, L, V (..., 3), by the model's own numpy evaluation, (...)."""
        N, L, V = np.broadcast_arrays(*(np.asarray(x, float) for x in (N, L, V)))
        return self.weight * MODELS[self.model].numpy(Directions(N, L, V), np.ones(1), self.params)[..., 0]


def matched_params(m, model: str) -> dict:
    """`model`'s parameters for material `m` (core/scene.py Material): those m has (its own models', and what
    the two share, as F0 from microfacet to microfacet), the others at their defaults (F0 = 1: no Fresnel);
    for another specular model with a width, the width the closed-form maps give for m's own
    (reflection.closed_form)."""
    own = {p.key: m.params.get(p.key, p.default) for p in MODELS[model].params}
    target, source = MODELS[model].width, MODELS[m.specular].width
    if model in (m.diffuse, m.specular) or target is None or source is None:
        return own
    own[target.param] = reflection.closed_form(m.specular, m.params[source.param], model)
    return own


def material_lobes(m, models: tuple[str, ...] = ()) -> list[Lobe]:
    """The lobes of material m: its own two terms (weights k_d and k_s, those of weight 0 left out), or each
    of `models` at matched_params, weighted by its term's k."""
    weight = {"diffuse": m.kd, "specular": m.ks}
    if not models:
        return [Lobe(getattr(m, t), matched_params(m, getattr(m, t)), weight[t]) for t in TERMS if weight[t] > 0]
    unknown = [name for name in models if name not in MODELS]
    if unknown:
        raise ValueError(f"unknown reflection models {unknown}; known: {', '.join(MODELS)}")
    return [Lobe(name, matched_params(m, name), weight[MODELS[name].term]) for name in models]


def half_maximum(lobe: Lobe) -> float:
    """The lobe's half-maximum width at normal incidence, radians: the light along N, the viewer swept in a
    plane through N, the angle from N (the mirror direction, the peak) at which the value first falls to
    half of its value there, by bisection to 1e-12 rad (between the last sample of a 0.5-degree scan above
    half and the first below). The width the closed-form maps match for the Phong family."""
    N = L = np.array([0.0, 0.0, 1.0])

    def value(a: float) -> float:
        return float(lobe.value(N, L, np.array([math.sin(a), 0.0, math.cos(a)])))

    half = 0.5 * value(0.0)
    if not half > 0.0:
        raise ValueError(f"{lobe.title} reflects nothing at normal incidence: it has no half maximum")
    step = math.radians(0.5)
    hi = next((k * step for k in range(1, 180) if value(k * step) < half), None)
    if hi is None:
        raise ValueError(f"{lobe.title} stays above half its peak to the horizon")
    lo = hi - step
    while hi - lo > 1e-12:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if value(mid) >= half else (lo, mid)
    return 0.5 * (lo + hi)


def unit(v) -> np.ndarray:
    v = np.asarray(v, float)
    n = np.linalg.norm(v)
    if not n > 0.0:
        raise ValueError(f"a direction needs a length > 0, got {v.tolist()}")
    return v / n


def tangent_frame(N, held, other=None) -> np.ndarray:
    """Rows T, B, N: T along `held`'s projection on the plane normal to N; where `held` is along N, along
    `other`'s; where both are, along whichever world axis is least along N."""
    N = unit(N)
    for d in (held, other):
        if d is None:
            continue
        t = np.asarray(d, float) - np.dot(d, N) * N
        if np.linalg.norm(t) > 1e-9 * max(np.linalg.norm(d), 1e-300):
            T = unit(t)
            return np.array([T, np.cross(N, T), N])
    axis = np.eye(3)[int(np.argmin(np.abs(N)))]
    T = unit(axis - np.dot(axis, N) * N)
    return np.array([T, np.cross(N, T), N])


def frame(N, L, V, over: str = "view") -> np.ndarray:
    """The tangent frame (rows T, B, N) the lobes of these directions are drawn and meshed in."""
    return _setup(N, L, V, over)[0]


def _setup(N, L, V, over: str):
    """(frame, held direction, free direction): the free direction is swept."""
    if over not in OVER:
        raise ValueError(f"over = {over!r} is not one of {list(OVER)}")
    L, V = unit(L), unit(V)
    held, free = (L, V) if over == "view" else (V, L)
    return tangent_frame(N, held, free), held, free


def _evaluate(lobe: Lobe, frame: np.ndarray, held: np.ndarray, dirs: np.ndarray, over: str) -> np.ndarray:
    N = np.broadcast_to(frame[2], dirs.shape)
    held = np.broadcast_to(held, dirs.shape)
    return lobe.value(N, held, dirs) if over == "view" else lobe.value(N, dirs, held)


@dataclass
class Polar:
    angles: np.ndarray  # (count,) radians from N, positive towards T
    values: dict[str, np.ndarray]  # per lobe title, (count,)
    held: float  # the held direction's angle in the plane (its projection)
    free: float  # the free direction's angle (its projection on the plane of incidence)
    free_off_plane: float  # the free direction's angle out of the plane of incidence, radians
    at_free: dict[str, float]  # each lobe's value at the free direction itself
    over: str


def polar(lobes: list[Lobe], N, L, V, over: str = "view", count: int = 721) -> Polar:
    """Each lobe in the plane of incidence (see the module docstring), and its value at the given free
    direction (V for over="view"), which may lie outside that plane."""
    frame, held, free = _setup(N, L, V, over)
    a = np.linspace(-0.5 * np.pi, 0.5 * np.pi, count)
    dirs = np.sin(a)[:, None] * frame[0] + np.cos(a)[:, None] * frame[2]
    values = {lobe.title: _evaluate(lobe, frame, held, dirs, over) for lobe in lobes}
    at_free = {lobe.title: float(_evaluate(lobe, frame, held, free[None], over)[0]) for lobe in lobes}
    local = frame @ free
    return Polar(
        a,
        values,
        math.atan2(float(frame[0] @ held), float(frame[2] @ held)),
        math.atan2(local[0], local[2]),
        math.asin(max(-1.0, min(1.0, local[1]))),
        at_free,
        over,
    )


def directions(frame: np.ndarray, rings: int, segments: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """theta (rings + 1,) from 0 to pi/2, phi (segments,) from 0, and the world directions (rings + 1,
    segments, 3)."""
    theta = np.linspace(0.0, 0.5 * np.pi, rings + 1)
    phi = np.arange(segments) * (2.0 * np.pi / segments)
    t, p = np.meshgrid(theta, phi, indexing="ij")
    local = np.stack([np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t)], axis=-1)
    return theta, phi, local @ frame


def hemisphere(lobes: list[Lobe], N, L, V, over: str = "view", rings: int = 45, segments: int = 96):
    """(frame, theta, phi, world directions, {title: values (rings + 1, segments)})."""
    frame, held, _ = _setup(N, L, V, over)
    theta, phi, dirs = directions(frame, rings, segments)
    return frame, theta, phi, dirs, {lobe.title: _evaluate(lobe, frame, held, dirs, over) for lobe in lobes}


def mesh(lobe: Lobe, N, L, V, over: str = "view", scale: float = 1.0, rings: int = 45, segments: int = 96):
    """The lobe as a closed surface in tangent-frame coordinates (x = T, y = B, z = N): vertex k at value x
    scale along its direction; vertex 0 the pole, then `rings` rings of `segments` down to the horizon,
    and last the origin, joined to the rim. Returns (vertices (V, 3), faces: a list of index tuples) and
    the local directions of the vertices (the origin's is N)."""
    frame, held, _ = _setup(N, L, V, over)
    _, _, dirs = directions(frame, rings, segments)
    r = _evaluate(lobe, frame, held, dirs, over) * scale
    local = dirs @ frame.T
    points = local * r[..., None]
    verts = [points[0, 0], *points[1:].reshape(-1, 3), np.zeros(3)]
    normals = [local[0, 0], *local[1:].reshape(-1, 3), np.array([0.0, 0.0, 1.0])]

    def ring(i, j):  # ring i = 1..rings, segment j
        return 1 + (i - 1) * segments + j % segments

    faces = [(0, ring(1, j), ring(1, j + 1)) for j in range(segments)]
    faces += [
        (ring(i, j), ring(i + 1, j), ring(i + 1, j + 1), ring(i, j + 1))
        for i in range(1, rings)
        for j in range(segments)
    ]
    origin = len(verts) - 1
    faces += [(ring(rings, j + 1), ring(rings, j), origin) for j in range(segments)]
    return np.array(verts), faces, np.array(normals)


# -- plots (matplotlib) -----------------------------------------------------------------------------


def can_plot() -> str | None:
    """Why the plots cannot be drawn here (no matplotlib: a Blender whose Python lacks it, the extension
    bundles no matplotlib wheel), or None. Everything above needs numpy only."""
    import importlib.util

    return None if importlib.util.find_spec("matplotlib") else "matplotlib is not installed in this Python"


def _polar_axes(fig, spec, p: Polar, lobes: list[Lobe], shape: bool, title: str):
    ax = fig.add_subplot(spec, projection="polar")
    ax.set_theta_zero_location("N")
    ax.set_theta_direction(-1)  # positive angles (towards T) to the right
    ax.set_thetamin(-90)
    ax.set_thetamax(90)
    top = 0.0
    for lobe in lobes:
        v = p.values[lobe.title]
        peak = float(v.max()) if shape else 1.0
        v = v / peak if peak > 0 else v
        top = max(top, float(v.max()))
        ax.plot(p.angles, v, color=colour_of(lobe.model), lw=1.6, label=lobe.title)
    top = top if top > 0 else 1.0
    held = "L" if p.over == "view" else "V"
    free = "V" if p.over == "view" else "L"
    ax.plot([p.held, p.held], [0, top], color="0.2", lw=1.0, ls="--")
    ax.annotate(held, (p.held, top), color="0.2", ha="center", va="bottom")
    ax.plot([p.free, p.free], [0, top], color="0.5", lw=0.8, ls=":")
    ax.annotate(free, (p.free, top), color="0.4", ha="center", va="bottom")
    ax.set_rmax(top * 1.05)
    ax.set_title(title, fontsize=9)
    ax.tick_params(labelsize=7)
    return ax


def _lobe_axes(fig, spec, lobes: list[Lobe], N, L, V, over: str, rings: int = 30, segments: int = 48):
    ax = fig.add_subplot(spec, projection="3d")
    frame, _, _, dirs, values = hemisphere(lobes, N, L, V, over, rings, segments)
    local = dirs @ frame.T
    shapes = {title: local * v[..., None] for title, v in values.items()}
    top = max((float(np.abs(xyz).max()) for xyz in shapes.values()), default=0.0) or 1.0
    for lobe in lobes:
        xyz = shapes[lobe.title]
        ax.plot_wireframe(*(xyz[..., k] for k in range(3)), color=colour_of(lobe.model), lw=0.4, alpha=0.8)
    held = frame @ unit(L if over == "view" else V)
    ax.plot([0, held[0] * top], [0, held[1] * top], [0, held[2] * top], color="0.2", ls="--", lw=1.0)
    ax.set_xlim(-top, top)
    ax.set_ylim(-top, top)
    ax.set_zlim(0, top)
    ax.set_box_aspect((2, 2, 1))
    ax.set_xlabel("T", fontsize=7)
    ax.set_ylabel("B", fontsize=7)
    ax.set_zlabel("N", fontsize=7)
    ax.tick_params(labelsize=6)
    ax.set_title("3D lobe (tangent frame)", fontsize=9)
    return ax


def figure(
    lobes: list[Lobe],
    N,
    L,
    V,
    over: str = "view",
    title: str = "",
    size: tuple[int, int] = (1200, 420),
    panels: tuple[str, ...] = ("values", "shape", "3d"),
    dpi: int = 100,
):
    """A matplotlib Figure (not drawn): the polar plot of the values ("values"), of each lobe over its own
    peak ("shape") and the 3D lobe ("3d"), the panels asked for, left to right."""
    from matplotlib.figure import Figure

    if not lobes:
        raise ValueError("a lobe plot needs at least one model")
    fig = Figure(figsize=(size[0] / dpi, size[1] / dpi), dpi=dpi)
    grid = fig.add_gridspec(1, len(panels))
    p = polar(lobes, N, L, V, over)
    held = "L" if over == "view" else "V"
    for k, panel in enumerate(panels):
        if panel == "values":
            _polar_axes(fig, grid[0, k], p, lobes, False, f"π f (N·L), {held} held")
        elif panel == "shape":
            _polar_axes(fig, grid[0, k], p, lobes, True, "each over its own peak")
        elif panel == "3d":
            _lobe_axes(fig, grid[0, k], lobes, N, L, V, over)
        else:
            raise ValueError(f"unknown panel {panel!r}; known: values, shape, 3d")
    handles, labels = fig.axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=min(len(lobes), 5), fontsize=7, frameon=False)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.subplots_adjust(left=0.03, right=0.97, top=0.85 if title else 0.9, bottom=0.16, wspace=0.25)
    return fig


def rgb(fig) -> np.ndarray:
    """The figure drawn, as an sRGB float array (H, W, 3) in [0, 1]."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[..., :3].astype(float) / 255.0


def save(fig, path) -> None:
    """The figure as PNG (written whole: a temporary file, then renamed)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig)
    replace_atomically(Path(path), lambda tmp: fig.savefig(tmp, format="png"))


def picture(lobes: list[Lobe], N, L, V, size: tuple[int, int], over: str = "view", title: str = "") -> np.ndarray:
    """One polar plot of the values at `size` (W, H) pixels, as sRGB (H, W, 3): a sheet's picture cell. The
    half disc fills the cell; the legend sits in its upper corners."""
    from matplotlib.figure import Figure

    dpi = 100
    fig = Figure(figsize=(size[0] / dpi, size[1] / dpi), dpi=dpi)
    ax = _polar_axes(fig, 111, polar(lobes, N, L, V, over), lobes, False, title)
    # A polar axes keeps a square box and centres the half disc in it: size the box so that the half disc
    # (radius R) spans the cell's width less room for the angle labels, and sits above a margin for the radii.
    w, h = size
    R = min(0.42 * w, (0.78 if title else 0.84) * h - 0.1 * h)
    centre = 0.1 * h + R / 2
    ax.set_position(((w / 2 - R) / w, (centre - R) / h, 2 * R / w, 2 * R / h))
    ax.legend(loc="upper left", bbox_to_anchor=(0.0, 1.0), bbox_transform=fig.transFigure, fontsize=7, frameon=False)
    return rgb(fig)
