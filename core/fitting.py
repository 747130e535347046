"""Fitted maps between the specular models' widths: least squares on the lobes (no bpy).

The closed-form maps of core/reflection/translate.py match one feature of a lobe each (a half-maximum
width in one plane, a peak's curvature). A fitted map asks instead which width of the target model comes
closest to the source's whole lobe: over the held lights of INCIDENCE (in the x-z plane, N = +z), the
viewer swept over the hemisphere (core/energy.py's directions and solid-angle weights, dense at the mirror
direction), it minimises the relative residual

    r(q) = min over s of  sqrt( sum w (a - s b(q))^2 / sum w a^2 )

of the source's term factor a (its k_s times pi f (N.L)) against the target's b at width q, the scale s
(the target's k_s, the source's being in a) solved in closed form, s = sum w a b / sum w b^2. The same residual
of the closed form's width is the measure of what that map leaves. The search is a grid in log q over
the range the target model declares (base.Width.search), then golden-section search in the bracket of the
grid's best.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import energy, reflection
from .lobes import Lobe
from .reflection import MODELS

INCIDENCE = (0.0, 20.0, 40.0, 60.0)  # degrees: the held lights the residual sums over
NODES = (64, 128)
GRID = 48


@dataclass(frozen=True)
class Match:
    """A target model's width for a source lobe: the parameter, the scale s and the residual r."""

    model: str
    params: dict
    scale: float
    residual: float

    @property
    def width(self) -> float:
        return self.params[MODELS[self.model].width.param]


class Samples:
    """The held lights and swept viewers the residual sums over, with their weights."""

    def __init__(self, incidence=INCIDENCE, nodes: tuple[int, int] = NODES):
        V, w = energy.hemisphere(nodes)
        L = np.stack([energy.view(math.radians(t)) for t in incidence])
        self.L = np.broadcast_to(L[:, None, None, :], (len(incidence), *V.shape)).reshape(-1, 3)
        self.V = np.broadcast_to(V, (len(incidence), *V.shape)).reshape(-1, 3)
        self.w = np.broadcast_to(w, (len(incidence), *w.shape)).reshape(-1)
        self.N = np.broadcast_to(energy.N, self.V.shape)

    def values(self, lobe: Lobe) -> np.ndarray:
        return lobe.value(self.N, self.L, self.V)


def residual(a: np.ndarray, b: np.ndarray, w: np.ndarray) -> tuple[float, float]:
    """(r, s): the relative residual of b scaled by its least-squares s against a, and that s."""
    bb = float(np.sum(w * b * b))
    s = float(np.sum(w * a * b)) / bb if bb > 0.0 else 0.0
    return math.sqrt(float(np.sum(w * (a - s * b) ** 2)) / float(np.sum(w * a * a))), s


def target_params(target: str, width: float, source: Lobe) -> dict:
    """The target model's parameters at `width`: those it shares with the source (microfacet to microfacet:
    F0) the source's, the others at their defaults (F0 = 1: no Fresnel)."""
    params = {p.key: source.params.get(p.key, p.default) for p in MODELS[target].params}
    params[MODELS[target].width.param] = width
    return params


def measure(source: Lobe, target: str, width: float, samples: Samples, a: np.ndarray | None = None) -> Match:
    """The target at `width` against the source lobe: its best scale and residual."""
    params = target_params(target, width, source)
    a = samples.values(source) if a is None else a
    r, s = residual(a, samples.values(Lobe(target, params)), samples.w)
    return Match(target, params, s, r)


def closed(source: Lobe, target: str, samples: Samples | None = None) -> Match:
    """The closed-form map (reflection.closed_form) and what it leaves."""
    key = MODELS[source.model].width.param
    width = reflection.closed_form(source.model, source.params[key], target)
    return measure(source, target, width, samples or Samples())


def fit(source: Lobe, target: str, samples: Samples | None = None) -> Match:
    """The target's width of least residual against the source lobe (see the module docstring)."""
    widths = reflection.widths()
    if target not in widths:
        raise ValueError(f"{target!r} has no width to fit; models with one: {', '.join(widths)}")
    samples = samples or Samples()
    a = samples.values(source)
    if not np.any(a > 0.0):
        raise ValueError(f"{source.model} reflects nothing over the fit's directions: no lobe to match")
    lo, hi = widths[target].search
    grid = np.geomspace(lo, hi, GRID)
    scores = [measure(source, target, float(q), samples, a).residual for q in grid]
    k = int(np.argmin(scores))
    x0, x1 = math.log(grid[max(k - 1, 0)]), math.log(grid[min(k + 1, GRID - 1)])

    def score(x: float) -> float:
        return measure(source, target, math.exp(x), samples, a).residual

    golden = (math.sqrt(5.0) - 1.0) / 2.0
    c, d = x1 - golden * (x1 - x0), x0 + golden * (x1 - x0)
    fc, fd = score(c), score(d)
    while x1 - x0 > 1e-7:
        if fc < fd:
            x1, d, fd = d, c, fc
            c = x1 - golden * (x1 - x0)
            fc = score(c)
        else:
            x0, c, fc = c, d, fd
            d = x0 + golden * (x1 - x0)
            fd = score(d)
    best = measure(source, target, math.exp(0.5 * (x0 + x1)), samples, a)
    edge = measure(source, target, float(grid[k]), samples, a)
    return best if best.residual <= edge.residual else edge


def table(sources: list[Lobe], targets: tuple[str, ...] | None = None) -> list[dict]:
    """For each source lobe and each other model of `targets` (default: the ladder, reflection.ladder), the
    closed form's width, scale and residual beside the fitted map's: one row each."""
    samples, rows = Samples(), []
    for source in sources:
        for target in targets or reflection.ladder():
            if target == source.model:
                continue
            c, f = closed(source, target, samples), fit(source, target, samples)
            key = MODELS[source.model].width.param
            rows.append(
                {
                    "source": source.model,
                    "source_width": source.params[key],
                    "target": target,
                    "parameter": MODELS[target].width.param,
                    "closed": c.width,
                    "closed_scale": c.scale,
                    "closed_residual": c.residual,
                    "fitted": f.width,
                    "fitted_scale": f.scale,
                    "fitted_residual": f.residual,
                }
            )
    return rows
