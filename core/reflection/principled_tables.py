"""The three tables Cycles' Principled BSDF reads (Blender 5.0, kernel/closure/bsdf_microfacet.h), computed
here by quadrature of the single-scatter GGX lobe, on Cycles' own grids, and their lookup as Cycles reads
them (kernel/util/lookup_table.h: linear in each axis, coordinates clamped to [0, 1]), in numpy (arrays or
core.interval's intervals) and as node arithmetic (no bpy).

- `E[mu, r]` (32 x 32): the directional albedo of GGX without Fresnel, roughness r, view cosine mu: the
  multiscatter energy compensation's E (`microfacet_ggx_preserve_energy`).
- `E_avg[r]` (32): its cosine-weighted average 2 int_0^1 mu E(mu) dmu, the compensation's E_avg.
- `S[z, mu, r]` (16 x 16 x 16): the dielectric Fresnel's interpolation factor averaged over the lobe,
  `ggx_gen_schlick_ior_s`: the mean over visible normals H (Heitz 2018's distribution D_V, given the view)
  of s(H.V) = (F(H.V, eta) - F0) / (1 - F0), counting 0 where the mirror direction about H is below the
  horizon; z = sqrt((eta - 1) / (eta + 1)). The dielectric layer's albedo is F0 + (1 - F0) S; it scales the
  diffuse layer under it (`closure_layering_weight`).

Grid node i of n is at i / (n - 1), clamped as Cycles' generator clamps it (r and mu to [1e-4, 1], z to
[1e-4, 0.99], eta = ior_from_F0(z^4)); each value is clamped to [0, 1]. Where Cycles' generator draws
2^20 to 2^26 Monte Carlo samples per entry, this module integrates over the unit square that Heitz's
sampling of D_V maps onto the visible normals, Gauss-Legendre at QUADRATURE nodes each way; at r = 1e-4
(alpha^2 below Cycles' delta threshold) the lobe is the mirror: E = 1, S = s(mu). `python -m
illumination_lab.core.reflection.principled_tables` recomputes TABLES_FILE (a minute); the import reads
it. Each entry's error against the exact integral and against Cycles' own table: docs/conventions.md,
"The Principled BSDF's tables".
"""

from __future__ import annotations

import hashlib
from functools import cache
from pathlib import Path

import numpy as np

from ..fold import is_number
from ..interval import Interval

TABLES_FILE = Path(__file__).with_name("principled_tables.npz")
QUADRATURE = 256  # Gauss-Legendre nodes each way on the unit square of D_V's sampling
AVERAGE_NODES = 64  # Gauss-Legendre nodes in mu for E_avg
SIZES = {"E": (32, 32), "E_avg": (32,), "S": (16, 16, 16)}  # (z,) (mu,) r: Cycles' layout, r innermost
# How far an entry may lie from Cycles' own (docs/conventions.md, "The Principled BSDF"): the standard
# deviation of Cycles' estimator at its sample count, 0.5 / sqrt(N) for a value in [0, 1] (1 / sqrt(N) for
# E_avg's 2 mu E in [0, 2]), plus this quadrature's error: twice its largest change at twice the nodes
# (1.34e-4, E at mu = 1, r = 9/31), the error of a rule converging at least as 1 / n.
QUADRATURE_ERROR = 3.0e-4
DEVIATION = {
    "E": 0.5 / 2.0**11.5 + QUADRATURE_ERROR,
    "E_avg": 1.0 / 2.0**13 + QUADRATURE_ERROR,
    "S": 0.5 / 2.0**10 + QUADRATURE_ERROR,
}
ALPHA2_DELTA = 2.0e-10  # Cycles' BSDF_ROUGHNESS_SQ_THRESH: below it the lobe is a mirror


def grid(n: int, lo: float = 1.0e-4, hi: float = 1.0) -> np.ndarray:
    return np.clip(np.arange(n) / (n - 1), lo, hi)


def f0_from_ior(eta):
    return ((eta - 1.0) / (eta + 1.0)) ** 2


def ior_from_f0(f0):
    """Cycles' ior_from_F0, F0 clamped to [0, 0.99]."""
    root = np.sqrt(np.clip(f0, 0.0, 0.99))
    return (1.0 + root) / (1.0 - root)


def fresnel_dielectric(c, eta):
    """The unpolarised Fresnel reflectance at cosine c >= 0 for relative index eta >= 1 (no total reflection)."""
    t = np.sqrt(np.maximum(eta * eta - (1.0 - c * c), 0.0)) / eta  # cos of the refracted angle
    rs = (c - eta * t) / (c + eta * t)
    rp = (t - eta * c) / (eta * c + t)
    return 0.5 * (rs * rs + rp * rp)


def interpolation_factor(c, eta):
    """s = (F(c, eta) - F0) / (1 - F0), clamped to [0, 1], as Cycles' Fresnel mode for the Principled BSDF."""
    f0 = f0_from_ior(eta)
    return np.clip((fresnel_dielectric(c, eta) - f0) / (1.0 - f0), 0.0, 1.0)


def smith_lambda(a2, c):
    c = np.maximum(c, 1.0e-12)
    return 0.5 * (np.sqrt(1.0 + a2 * np.maximum(1.0 / (c * c) - 1.0, 0.0)) - 1.0)


@cache
def _square(n: int):
    x, w = np.polynomial.legendre.leggauss(n)
    x, w = 0.5 * (x + 1.0), 0.5 * w
    u1, u2 = np.meshgrid(x, x, indexing="ij")
    return u1, u2, np.outer(w, w)


def visible_normals(alpha: float, mu: float, n: int):
    """Heitz 2018's map of the unit square onto the visible normals H for the view (sin, 0, mu), at the
    Gauss-Legendre nodes; returns H (n, n, 3) and the weights (n, n), which sum to 1."""
    u1, u2, w = _square(n)
    v = np.array([alpha * np.sqrt(1.0 - mu * mu), 0.0, mu])
    v /= np.linalg.norm(v)
    t1_axis, t2_axis = np.array([0.0, 1.0, 0.0]), np.cross(v, [0.0, 1.0, 0.0])
    radius, phi = np.sqrt(u1), 2.0 * np.pi * u2
    t1, t2 = radius * np.cos(phi), radius * np.sin(phi)
    h = 0.5 * (1.0 + v[2])
    t2 = (1.0 - h) * np.sqrt(1.0 - t1 * t1) + h * t2
    tz = np.sqrt(np.maximum(1.0 - t1 * t1 - t2 * t2, 0.0))
    m = t1[..., None] * t1_axis + t2[..., None] * t2_axis + tz[..., None] * v
    H = np.stack([alpha * m[..., 0], alpha * m[..., 1], np.maximum(m[..., 2], 0.0)], axis=-1)
    return H / np.linalg.norm(H, axis=-1, keepdims=True), w


def lobe(r: float, mu: float, n: int = QUADRATURE):
    """The visible normals' weights (zero where the mirror direction is below the horizon), H.V and the
    weight G2 / G1(V) of the lobe's albedo, at the quadrature's nodes."""
    alpha = r * r
    V = np.array([np.sqrt(1.0 - mu * mu), 0.0, mu])
    H, w = visible_normals(alpha, mu, n)
    hv = H @ V
    out_z = 2.0 * hv * H[..., 2] - mu
    w = np.where(out_z > 0.0, w, 0.0)
    a2 = alpha * alpha
    li = smith_lambda(a2, mu)
    return w, hv, (1.0 + li) / (1.0 + li + smith_lambda(a2, out_z))


def albedo(r: float, mu: float, n: int = QUADRATURE) -> float:
    if r**4 < ALPHA2_DELTA:
        return 1.0
    w, _, g = lobe(r, mu, n)
    return float(np.sum(w * g))


def factor(r: float, mu: float, etas: np.ndarray, n: int = QUADRATURE) -> np.ndarray:
    if r**4 < ALPHA2_DELTA:
        return interpolation_factor(mu, etas)
    w, hv, _ = lobe(r, mu, n)
    return np.array([np.sum(w * interpolation_factor(hv, eta)) for eta in etas])


def compute(n: int = QUADRATURE, average_nodes: int = AVERAGE_NODES) -> dict[str, np.ndarray]:
    """The three tables, Cycles' layout (r the last axis), float64."""
    rs, mus = grid(32), grid(32)
    E = np.array([[albedo(r, mu, n) for r in rs] for mu in mus])
    x, w = np.polynomial.legendre.leggauss(average_nodes)
    x, w = 0.5 * (x + 1.0), 0.5 * w
    E_avg = np.array([sum(wi * 2.0 * xi * albedo(r, xi, n) for xi, wi in zip(x, w, strict=True)) for r in rs])
    etas = ior_from_f0(grid(16, 1.0e-4, 0.99) ** 4)
    S = np.array([[factor(r, mu, etas, n) for r in grid(16)] for mu in grid(16)])  # (mu, r, z)
    return {"E": np.clip(E, 0, 1), "E_avg": np.clip(E_avg, 0, 1), "S": np.clip(S.transpose(2, 0, 1), 0, 1)}


@cache
def tables() -> dict[str, np.ndarray]:
    with np.load(TABLES_FILE) as data:
        out = {name: data[name] for name in SIZES}
    for name, shape in SIZES.items():
        if out[name].shape != shape:
            raise ValueError(f"{TABLES_FILE.name}: table {name} is {out[name].shape}, not {shape}")
    return out


# -- the lookup: Cycles' linear interpolation as a sum of hat functions, one per node ---------------------


def hats(x, n: int):
    """The weights lookup_table_read gives the n nodes at x: max(1 - |x' - i|, 0), x' = clamp(x, 0, 1)(n - 1);
    (..., n) for x (...), arrays or intervals."""
    t = np.clip(x, 0.0, 1.0) * float(n - 1)
    return np.maximum(1.0 - np.abs(t[..., None] - np.arange(n, dtype=float)), 0.0)


def table(name: str, coordinates) -> np.ndarray | Interval:
    """The table, or on intervals its entries widened by DEVIATION: what Cycles' own entries may be."""
    values = tables()[name]
    if any(isinstance(x, Interval) for x in coordinates):
        return Interval(values - DEVIATION[name], values + DEVIATION[name])
    return values


def _contract(values, weights, axis: int):
    """sum_i table[..., i, ...] weights[..., i] along `axis` (negative) of the table."""
    index = (..., *([slice(None)] + [None] * (-1 - axis)))
    return np.sum(values * weights[index], axis=axis)


def energy(r, mu):
    """E(r, mu): the hats in r first (a material's), then in mu (a pixel's)."""
    return _contract(_contract(table("E", (r, mu)), hats(r, 32), -1), hats(mu, 32), -1)


def energy_average(r):
    return _contract(table("E_avg", (r,)), hats(r, 32), -1)


def dielectric_factor(r, mu, z):
    """S(r, mu, z): the hats in r, then z (a material's), then mu (a pixel's)."""
    by_z = _contract(table("S", (r, mu, z)), hats(r, 16), -1)  # (..., z, mu)
    return _contract(_contract(by_z, hats(z, 16), -2), hats(mu, 16), -1)


# -- the same as nodes: a constant coordinate folds its axis away; a socket reads the table from groups ---
# built once per file (Graph.shared), three entries a Vector Math node, a few dozen nodes a group.


def hats_nodes(g, x, n: int):
    """The hats of a constant x (numbers); else of a socket, as Math nodes."""
    if is_number(x):
        return list(hats(np.float64(x), n))
    t = g.mul(g.math("MAXIMUM", x, 0.0, clamp=True), float(n - 1))
    return [
        g.math("MAXIMUM", g.math("SUBTRACT", 1.0, g.math("ABSOLUTE", g.math("SUBTRACT", t, float(i)))), 0.0)
        for i in range(n)
    ]


def dot_nodes(g, values, weights):
    """sum_i values[i] weights[i]: a number where all are, else a chain of Multiply Add nodes."""
    if all(is_number(v) for v in values) and all(is_number(w) for w in weights):
        return float(np.dot(np.asarray(values, float), np.asarray(weights, float)))
    total = 0.0
    for v, w in zip(values, weights, strict=True):
        if (is_number(v) and v == 0.0) or (is_number(w) and w == 0.0):
            continue
        total = g.mul(v, w) if is_number(total) and total == 0.0 else g.math("MULTIPLY_ADD", v, w, total)
    return total


def _blocks(rows: np.ndarray) -> list[np.ndarray]:
    """The rows of a (m, n) table three at a time, the last padded with zero rows."""
    padded = np.zeros((-(-rows.shape[0] // 3) * 3, rows.shape[1]))
    padded[: rows.shape[0]] = rows
    return [padded[k : k + 3] for k in range(0, padded.shape[0], 3)]


def _multiply_add(g, a, b, c):
    """a b + c per component, b a number's socket taken as (b, b, b): one Vector Math node."""
    node = g.node("ShaderNodeVectorMath", operation="MULTIPLY_ADD")
    b = (float(b),) * 3 if is_number(b) else b
    for socket, value in zip(node.inputs, (a, b, c), strict=False):
        g.feed(socket, value)
    return node.outputs["Vector"]


def _weighted(g, vectors, weights):
    """sum_i vectors[i] weights[i] for socket weights: a chain of Vector Math Multiply Add nodes."""
    total = None
    for v, w in zip(vectors, weights, strict=True):
        total = g.vec("SCALE", v, scale=w) if total is None else _multiply_add(g, v, w, total)
    return total


def _block_nodes(g, block: np.ndarray, weights):
    """The three rows of `block` times the weights (sockets): a vector, one Multiply Add per column."""
    return _weighted(g, [tuple(float(v) for v in column) for column in block.T], weights)


def _along_mu(g, blocks, mu, n: int):
    """sum_j row_j h_j(mu) for rows held three to a vector: each block against its three hats."""
    t = g.mul(g.math("MAXIMUM", mu, 0.0, clamp=True), float(n - 1), label="μ (n − 1)")
    total = 0.0
    for k, block in enumerate(blocks):
        offset = g.vec("ABSOLUTE", g.vec("SUBTRACT", t, (3.0 * k, 3.0 * k + 1.0, 3.0 * k + 2.0)))
        h = g.vec("MAXIMUM", g.vec("SUBTRACT", (1.0, 1.0, 1.0), offset), (0.0, 0.0, 0.0), label="hats")
        total = g.add(total, g.vec("DOT_PRODUCT", block, h))
    return total


@cache
def _digest() -> str:
    return hashlib.sha1(b"".join(tables()[k].tobytes() for k in SIZES)).hexdigest()[:6]


def _name(*parts) -> str:
    """A table group's name, with the tables' digest: a file keeps groups of other tables apart."""
    return " ".join(("IL Principled", *map(str, parts), _digest()))


def _rows_group(g, name: str, rows: np.ndarray, r):
    """A group r -> the rows of `rows` (m, n_r) at r, three to a vector output."""
    blocks = _blocks(rows)

    def build(sub, s):
        hr = hats_nodes(sub, s["r"], rows.shape[1])
        return {f"rows {k}": _block_nodes(sub, b, hr) for k, b in enumerate(blocks)}

    outputs = {f"rows {k}": "vector" for k in range(len(blocks))}
    out = g.shared(name, {"r": "float"}, outputs, build, r=r)
    return [out[key] for key in outputs]


def energy_nodes(g, r, mu):
    E = tables()["E"]
    if is_number(r):
        return dot_nodes(g, E @ hats(np.float64(r), 32), hats_nodes(g, mu, 32))

    def build(sub, s):
        return {"E": _along_mu(sub, _rows_group(sub, _name("E rows"), E, s["r"]), s["mu"], 32)}

    return g.shared(_name("E"), {"r": "float", "mu": "float"}, {"E": "float"}, build, r=r, mu=mu)["E"]


def energy_average_nodes(g, r):
    return dot_nodes(g, tables()["E_avg"], hats_nodes(g, r, 32))


def dielectric_factor_nodes(g, r, mu, z):
    S = tables()["S"]
    if is_number(r) and is_number(z):
        row = np.tensordot(hats(np.float64(z), 16), S @ hats(np.float64(r), 16), axes=1)
        return dot_nodes(g, row, hats_nodes(g, mu, 16))

    def build(sub, s):
        hz = hats_nodes(sub, s["z"], 16)
        planes = [_rows_group(sub, _name("S plane", k), S[k], s["r"]) for k in range(16)]
        blocks = [_weighted(sub, [plane[j] for plane in planes], hz) for j in range(len(planes[0]))]
        return {"S": _along_mu(sub, blocks, s["mu"], 16)}

    inputs = {"r": "float", "mu": "float", "z": "float"}
    return g.shared(_name("S"), inputs, {"S": "float"}, build, r=r, mu=mu, z=z)["S"]


if __name__ == "__main__":
    import time

    start = time.perf_counter()
    np.savez_compressed(TABLES_FILE, **compute())
    print(f"{TABLES_FILE} in {time.perf_counter() - start:.0f} s")
