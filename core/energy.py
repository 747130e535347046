"""Energy: a reflection model's directional albedo by quadrature over the hemisphere, and the white furnace
(a scene under uniform white light) that shows it per pixel (no bpy).

A model gives the term factor pi f (N.L) for a unit light (docs/conventions.md), so the albedo for a
viewer at theta_V is a(V) = integral of f (N.L) over the light's hemisphere = (1 / pi) integral of the
model's value, taken in (theta_L, phi_L) about N = +z with the viewer in the x-z plane at phi = 0:
Gauss-Legendre in theta_L on [0, pi/2], with the sin(theta_L) of the solid angle, and the trapezoid rule
in psi, phi_L = psi + c sin(psi): a periodic substitution, so still spectrally accurate, that puts the
nodes 1 / (1 - c) = 100 times closer at phi_L = pi, the azimuth of every specular lobe. Blinn's lobe needs
it: at grazing view it is about 2 cos(theta_V) / sqrt(n) wide across the plane of incidence, 1e-3 rad at
theta_V = 89 degrees and n = 1000, where 512 uniform nodes in phi read 53 % high.

Its error, measured over the Phong family (n = 0 to 1000, theta_V = 0 to 89 degrees): against the closed
forms at normal incidence under 2e-14; against the same rule at twice the nodes each way under 2.5e-6
(Phong's (R.V)^1, whose clamp at R.V = 0 is a kink inside the hemisphere), 3e-7 elsewhere.
`albedo_and_error` states each value's error as its change from the rule at half the nodes each way, which
for a rule that converges is more than the error of the finer one.

A step inside a cell of the rule is what no node count cures: the glossy toon's hard circle about the
mirror direction crosses the cells of (theta_L, phi_L), and the stated error fell only as 1 / nodes
(1.3e-3 at size 0.5). So a model may declare where its lobe steps or kinks (base.Edges: circles about N or
about the mirror direction), and `rings` integrates it in rings about that axis, split at those circles
and clipped to the lit arc of each ring: no cell straddles an edge, and the toons' stated error is
float64's (under 1e-14; against the closed forms, tests/reflection/test_toon.py, the same).

Under a uniform white light of radiance 1 (the white furnace) a point reflects exactly its albedo at its
own view angle: a(V) = integral of f L_i (N.L) with L_i = 1. A model that keeps energy reads at most 1
everywhere; one that gains (a lobe whose normalisation is approximate, k_d + k_s > 1) reads above 1.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from . import illumination, reference
from .camera import view_vectors
from .reflection import MODELS
from .reflection.directions import Directions
from .scene import Object, Options, Scene

NODES = (256, 512)  # Gauss-Legendre nodes in theta_L, trapezoid nodes in phi_L
WARP = 0.99  # c of phi = psi + c sin(psi): nodes 1 / (1 - c) times closer at phi = pi
N = np.array([0.0, 0.0, 1.0])


def hemisphere(nodes: tuple[int, int] = NODES, c: float = WARP) -> tuple[np.ndarray, np.ndarray]:
    """Directions L (T, P, 3) over the hemisphere about +z and their solid-angle weights (T, P): the sum of
    w g(L) approximates the integral of g over the hemisphere."""
    x, w = np.polynomial.legendre.leggauss(nodes[0])
    theta = (x + 1.0) * np.pi / 4.0  # [-1, 1] -> [0, pi/2]
    w_theta = w * np.pi / 4.0 * np.sin(theta)
    psi = np.pi + np.arange(nodes[1]) * (2.0 * np.pi / nodes[1])  # a node at phi = pi
    phi = psi + c * np.sin(psi)
    w_phi = (1.0 + c * np.cos(psi)) * (2.0 * np.pi / nodes[1])
    t, p = np.meshgrid(theta, phi, indexing="ij")
    L = np.stack([np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t)], axis=-1)
    return L, w_theta[:, None] * w_phi[None, :]


def view(theta_v: float) -> np.ndarray:
    """The unit viewer direction at theta_v (radians) from N = +z in the x-z plane, towards +x."""
    return np.array([math.sin(theta_v), 0.0, math.cos(theta_v)])


def rings(axis: np.ndarray, edges, nodes: tuple[int, int] = NODES) -> tuple[np.ndarray, np.ndarray]:
    """Directions L (K, P, 3) over the hemisphere about N = +z, in rings about the unit `axis`, and their
    solid-angle weights (K, P), for a lobe that steps or kinks on the circles of angular radii `edges` about
    `axis` (base.Edges): Gauss-Legendre in the ring's radius alpha, split at each edge, so that no cell of
    the rule straddles one, and in the azimuth beta over each ring's lit arc only, N.L > 0:

        N.L = cos(alpha) cos(g) + sin(alpha) sin(g) cos(beta),  g the axis' angle from N,

    lit for |beta| < arccos(-cot(alpha) cot(g)), so the horizon is the arc's end, not a step inside it. The
    arc's length has square-root ends where a ring touches the horizon (alpha = pi/2 -+ g): split there too.
    Each piece takes nodes[0] / 16 radii and its share of nodes[0] by length, so that every piece has
    fewer at half the nodes (the stated error's rule, `albedo_and_error`); nodes[1] azimuths per arc."""
    cos_g = float(np.clip(axis[2], -1.0, 1.0))
    g = math.acos(cos_g)
    end = min(math.pi, 0.5 * math.pi + g)  # past it every ring lies below the horizon
    cuts = {0.0, end, *(a for a in (0.5 * math.pi - g, *edges) if 0.0 < a < end)}
    cuts = np.array(sorted(cuts))
    alphas, weights = [], []
    for lo, hi in itertools.pairwise(cuts):
        x, w = np.polynomial.legendre.leggauss(nodes[0] // 16 + math.ceil(nodes[0] * (hi - lo) / end))
        # alpha = mid + half sin(pi x / 2): alpha - lo grows as (1 + x)^2, so sqrt(alpha - lo) is smooth in x
        half = (hi - lo) / 2.0
        alphas.append(lo + half + half * np.sin(0.5 * np.pi * x))
        weights.append(w * half * 0.5 * np.pi * np.cos(0.5 * np.pi * x))
    alpha, w_alpha = np.concatenate(alphas), np.concatenate(weights)
    sin_g = math.sin(g)
    if sin_g < 1e-12:  # the axis is N: whole rings above the horizon, none below
        arc = np.where(np.cos(alpha) > 0.0, np.pi, 0.0)
    else:
        arc = np.arccos(np.clip(-np.cos(alpha) * cos_g / (np.sin(alpha) * sin_g), -1.0, 1.0))
    x, w = np.polynomial.legendre.leggauss(nodes[1])
    beta = arc[:, None] * x[None, :]
    # T1 in the plane of N and the axis, towards N (any one when they coincide), T2 = axis x T1
    t1 = (N - cos_g * axis) / sin_g if sin_g >= 1e-12 else np.array([1.0, 0.0, 0.0])
    t2 = np.cross(axis, t1)
    a = alpha[:, None, None]
    ring = np.cos(beta)[..., None] * t1 + np.sin(beta)[..., None] * t2
    L = np.cos(a) * axis + np.sin(a) * ring
    return L, (w_alpha * np.sin(alpha) * arc)[:, None] * w[None, :]


def albedo(model, params: dict, theta_v: float, colour=1.0, nodes: tuple[int, int] = NODES):
    """a(V) of `model` (anything with a ReflectionModel's `numpy`) for the viewer at theta_v radians from N:
    a float for a scalar colour, else one value per channel of `colour` (a model may be non-linear in it:
    oren-nayar-cycles' multiple scattering). A model that declares its edges (base.Edges) is integrated in
    rings about its axis, split at them (`rings`); the rest over `hemisphere`."""
    edges = getattr(model, "edges", None)
    if edges is None:
        L, w = hemisphere(nodes)
    else:
        v = view(theta_v)
        axis = {"normal": N, "mirror": 2.0 * v[2] * N - v}[edges.axis]
        L, w = rings(axis, edges.angles(params), nodes)
    V = np.broadcast_to(view(theta_v), L.shape)
    rgb = np.ndim(colour) > 0
    value = model.numpy(Directions(np.broadcast_to(N, L.shape), L, V), np.atleast_1d(np.asarray(colour, float)), params)
    a = np.einsum("tp,tpc->c", w, value) / np.pi
    return a if rgb else float(a[0])


def albedo_and_error(model, params: dict, theta_v: float, colour=1.0, nodes: tuple[int, int] = NODES):
    """(albedo, its error): the error stated as the change from the rule at half the nodes each way."""
    fine = albedo(model, params, theta_v, colour, nodes)
    coarse = albedo(model, params, theta_v, colour, (nodes[0] // 2, nodes[1] // 2))
    return fine, np.abs(fine - coarse) if np.ndim(fine) else abs(fine - coarse)


def albedo_curve(model, params: dict, thetas, colour=1.0, nodes: tuple[int, int] = NODES):
    """a(theta) at each of `thetas` (radians) and each value's error: two arrays (len(thetas), ...)."""
    pairs = [albedo_and_error(model, params, float(t), colour, nodes) for t in thetas]
    return np.array([p[0] for p in pairs]), np.array([p[1] for p in pairs])


# -- the white furnace, per pixel -----------------------------------------------------------------------

TABLE = 128  # view cosines tabulated per material and term; the pixels interpolate between them
FURNACE_NODES = (96, 192)  # the furnace's quadrature: its error is stated with the rest


def term_colours(m) -> dict:
    """Each term's colour: k_d O_d and k_s O_s (core/illumination.py)."""
    return {"diffuse": m.kd * np.asarray(m.Od, float), "specular": m.ks * np.asarray(m.Os, float)}


def furnace_table(model, params: dict, colour, lowest: float, size: int = TABLE, nodes=FURNACE_NODES):
    """The albedo of one term at `size` view cosines evenly spaced in [lowest, 1], per channel, and the error
    of interpolating it linearly together with that of the quadrature: the albedo at the midpoints against
    the interpolation there, plus the largest quadrature error (albedo_and_error's). Returns (cosines,
    table (size, 3), error)."""
    mus = np.linspace(lowest, 1.0, size)
    table, quad = albedo_curve(model, params, np.arccos(mus), colour, nodes)
    mids = 0.5 * (mus[1:] + mus[:-1])
    exact, quad_mid = albedo_curve(model, params, np.arccos(mids), colour, nodes)
    interpolated = 0.5 * (table[1:] + table[:-1])
    return mus, table, float(np.abs(exact - interpolated).max() + max(quad.max(), quad_mid.max()))


def furnace(desc: Scene, size: int = TABLE, nodes=FURNACE_NODES) -> tuple[np.ndarray, float]:
    """The white furnace of `desc` in numpy: every covered pixel reflects its material's albedo at that
    pixel's view angle, k_d O_d a_d(theta_V) + k_s O_s a_s(theta_V) (the terms the options switch on; no
    ambient, no intrinsic, no lights: the only light is the furnace's radiance 1 from every direction; no
    saturation, so a model that gains shows above 1). The albedo is tabulated in cos(theta_V) over the
    image's own range and interpolated; returns RGBA (H, W, 4) float32 and the largest error of a pixel
    (interpolation and quadrature, the terms' errors added)."""
    for key, m in desc.materials.items():
        if m.checker > 0.0:
            raise ValueError(f"white furnace: material {key!r} has a checker; the furnace takes uniform colours")
    g = reference.geometry(desc)
    V = view_vectors(desc.camera, g["P"])[0]
    mu = np.clip(np.sum(g["N"] * V, axis=-1), 0.0, 1.0)
    rgba = np.zeros((*mu.shape, 4), np.float32)
    error = 0.0
    for k, ob in enumerate(desc.objects):
        mask = g["index"] == k
        if not mask.any():
            continue
        m = desc.materials[ob.material]
        colours, value, own_error = term_colours(m), np.zeros((int(mask.sum()), 3)), 0.0
        lowest = min(float(mu[mask].min()), 0.999)
        for term, colour in colours.items():
            if not getattr(desc.options, term) or not colour.any():
                continue
            mus, table, err = furnace_table(MODELS[getattr(m, term)], m.params, colour, lowest, size, nodes)
            value += np.stack([np.interp(mu[mask], mus, table[:, c]) for c in range(3)], axis=-1)
            own_error += err
        error = max(error, own_error)
        rgba[mask, :3], rgba[mask, 3] = value, 1.0
    return rgba, error


def furnace_scene(material, size: tuple[int, int] = (96, 96)) -> Scene:
    """One unit sphere of `material` filling the frame, no lights, no ambient: the white furnace's scene (the
    furnace's light is the world's, which a description does not hold; numpy's `furnace` and the Cycles
    furnace, renderers/furnace.py, each supply it)."""
    from .presets import front_camera

    desc = Scene(
        camera=front_camera(size, 2.9),
        objects=[Object(name="Sphere", material="m")],
        materials={"m": material},
        ambient=(0.0, 0.0, 0.0),
        options=Options(ambient=False, saturation="none"),
    )
    return Scene.from_dict(desc.to_dict())  # through the gate


# -- S11: where the slides' model passes 1, and why ------------------------------------------------------

CAUSES = ("model", "light", "sum")
CAUSE_HELP = {
    "model": "the terms pass 1 under a unit light: k_d (N.L) + k_s (R.V)^n > 1, possible only where "
    "k_d + k_s > 1 for the slides' Lambert and Phong (a normalised lobe's peak, for the others)",
    "light": "a light brighter than 1: I_L times terms below 1 passes 1",
    "sum": "no one light passes 1: the ambient term, k_i and the lights together do",
}


def saturation_causes(desc: Scene) -> tuple[np.ndarray, list[dict]]:
    """Where the slides' sum passes 1 before S11's clamp (the reference with saturation "none", before fog),
    each such pixel given the first cause of CAUSES that holds there (see CAUSE_HELP): an index image (H, W),
    -1 where the pixel stays within 1, and one record per material with k_d + k_s, its largest value, its
    pixels over 1 and how many each cause has."""
    g = reference.geometry(desc)
    V = view_vectors(desc.camera, g["P"])[0]
    cause = np.full(g["index"].shape, -1)
    records = []
    for k, ob in enumerate(desc.objects):
        mask = g["index"] == k
        if not mask.any() or ob.shape == "mesh":  # flat and Gouraud sum per face or vertex: not per pixel
            continue
        m = desc.materials[ob.material]
        P, N, Vk = g["P"][mask], g["N"][mask], V[mask]
        total = illumination.intensity(P, N, Vk, m, desc.lights, desc.ambient, desc.options)
        Od = illumination.object_colour(P, m)
        colours = {"diffuse": m.kd * Od, "specular": np.multiply(m.ks, m.Os)}
        unit_terms, lit = np.zeros(len(P)), np.zeros(len(P))
        for light in desc.lights:
            L, _ = illumination.light_vector(light, P)
            u = illumination.reflected(Directions(N, L, Vk), m, colours, desc.options).max(axis=-1)
            unit_terms = np.maximum(unit_terms, u)
            lit = np.maximum(lit, (illumination.light_contribution(light, P, N, Vk, m, colours, desc.options)).max(-1))
        over = total.max(axis=-1) > 1.0
        here = np.where(unit_terms > 1.0, 0, np.where(lit > 1.0, 1, 2))
        cause[mask] = np.where(over, here, -1)
        records.append(
            {
                "object": ob.name,
                "material": ob.material,
                "kd_plus_ks": m.kd + m.ks,
                "largest": float(total.max()),
                "over": int(over.sum()),
                "pixels": int(mask.sum()),
                **{c: int((over & (here == i)).sum()) for i, c in enumerate(CAUSES)},
            }
        )
    return cause, records
