"""The slides' local illumination model (S2-S12) in numpy, float64, vectorised over shading points: the
sum of k_i, the ambient term and every light's f_at I_L (diffuse + specular), each term's reflection
model taken from core/reflection, then depth fog and saturation.

This is the reference the node groups are checked against. Each edge case is decided once here and
the node groups follow the same rule (docs/conventions.md has the table and the reasons):

- A zero vector normalises to zero (as Blender's Normalize node does): a zero normal, or a light
  exactly at the surface point (d = 0), gives N.L = 0, so no diffuse and no highlight.
- N.L <= 0: no diffuse and no highlight (the light is behind the surface, S4).
- R.V is clamped to [0, 1] before any power; pow(0, 0) = 1, so Phong's n = 0 lights the whole lit side.
- f_at = 1 / max(c1 + c2 d + c3 d^2, 1): equal to min(1/q, 1) for q > 0, and 1 (the limit) for q = 0,
  so it never divides by zero. Directional lights have f_at = 1.
- Spot (Warn, S12): (-L.D)^p where -L.D > cos(gamma), 0 elsewhere.
- Fog (S8): t = clamp((Z - Z_A) / max(Z_B - Z_A, FOG_EPS), 0, 1), S = clamp(S_A + t (S_B - S_A), 0, 1),
  I' = I + S (I_B - I). Z_A >= Z_B is a step from S_A to S_B at Z_A.
- Saturation "clamp" truncates each channel to [0, 1] after fog, at the device (S11).
"""

from __future__ import annotations

import numpy as np

from . import reflection
from .reflection.directions import Directions
from .scene import Fog, Light, Material, Options
from .vectors import array, dot, length, normalize

FOG_EPS = 1.0e-6  # smallest fog ramp Z_B - Z_A; shorter ramps become a step at Z_A
# The reach of the ray-traced paths' ambient occlusion (nodes/bsdf.py, renderers/mitsuba_path.py): far enough
# to stand for a uniform world around the whole scene
AO_DISTANCE = 1.0e3


def attenuation(d: np.ndarray, c1: float, c2: float, c3: float) -> np.ndarray:
    """S7: f_at = min(1 / (c1 + c2 d + c3 d^2), 1), written so that q = 0 gives 1."""
    return 1.0 / np.maximum(c1 + c2 * d + c3 * d * d, 1.0)


def light_vector(light: Light, P: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
    """Unit L from each point towards the light, and the distance d (None for a directional light)."""
    if light.type == "directional":
        L = normalize(-array(light.direction))
        return np.broadcast_to(L, P.shape), None
    to_light = array(light.location) - P
    return normalize(to_light), length(to_light)


def spot_factor(light: Light, L: np.ndarray) -> np.ndarray:
    """S12 (Warn): (-L.D)^p inside the cone of half-angle gamma around D, 0 outside."""
    cos_angle = dot(-L, normalize(array(light.direction)))
    inside = cos_angle > np.cos(light.spot_angle)
    return np.where(inside, np.power(np.maximum(cos_angle, 0.0), light.spot_exponent), 0.0)


def reflected(d: Directions, m: Material, colours: dict, options: Options) -> np.ndarray:
    """The diffuse and specular terms of one unit-intensity light, each by the material's model (S4-S6, S9).
    `colours` holds each term's colour: k_d O_d and k_s O_s."""
    out = np.zeros(np.broadcast_shapes((*d.NL.shape[:-1], 3), np.shape(colours["diffuse"])))
    for term in reflection.TERMS:
        if getattr(options, term):
            out = out + reflection.MODELS[getattr(m, term)].numpy(d, colours[term], m.params)
    return out


def object_colour(P: np.ndarray, m: Material) -> np.ndarray:
    """O_d at each point: O_d, or O_d2 on the odd squares of a checker of side `checker` in world X, Y."""
    Od = np.broadcast_to(array(m.Od), (*P.shape[:-1], 3))
    if m.checker <= 0.0:
        return Od
    odd = (np.floor(P[..., 0:1] / m.checker) + np.floor(P[..., 1:2] / m.checker)) % 2.0
    return Od + odd * (array(m.Od2) - Od)


def light_contribution(light: Light, P, N, V, m: Material, colours: dict, options: Options) -> np.ndarray:
    """f_at I_L (diffuse + specular) for one light, spot factor included (S7, S10, S12)."""
    L, d = light_vector(light, P)
    c = reflected(Directions(N, L, V), m, colours, options)
    if light.type == "spot":
        c = c * spot_factor(light, L)
    if d is not None and options.attenuation:
        c = c * attenuation(d, light.c1, light.c2, light.c3)
    return c * array(light.color)


def fog_amount(Z: np.ndarray, fog: Fog) -> np.ndarray:
    """S8: the fog amount S at view depth Z."""
    t = np.clip((Z - fog.z_a) / np.maximum(fog.z_b - fog.z_a, FOG_EPS), 0.0, 1.0)
    return np.clip(fog.s_a + t * (fog.s_b - fog.s_a), 0.0, 1.0)


def intensity(P, N, V, m: Material, lights: list[Light], ambient, options: Options, visible=None) -> np.ndarray:
    """I of S2-S10 at points P (..., 3) with normals N and view vectors V: k_i + ambient + the lights.

    `visible`, if given, holds per light a (..., 1) blocking factor (S16) that scales its contribution.
    """
    N, V = normalize(array(N)), normalize(array(V))
    P = array(P)
    Od = object_colour(P, m)
    total = np.zeros((*P.shape[:-1], 3))
    if options.intrinsic:
        total = total + m.ki
    if options.ambient:
        total = total + np.multiply(ambient, m.ka * Od)
    colours = {"diffuse": m.kd * Od, "specular": np.multiply(m.ks, m.Os)}
    for i, light in enumerate(lights):
        c = light_contribution(light, P, N, V, m, colours, options)
        total = total + (c if visible is None else c * visible[i])
    return total


def fog_and_saturate(I: np.ndarray, Z, fog: Fog, options: Options) -> np.ndarray:
    """What happens after I, per pixel whatever the shading model: depth fog (S8), then the clamp (S11)."""
    if fog.enabled:
        S = fog_amount(array(Z), fog)
        I = I + S * (array(fog.color) - I)
    return np.clip(I, 0.0, 1.0) if options.saturation == "clamp" else I


def shade(P, N, V, Z, m: Material, lights: list[Light], ambient, fog: Fog, options: Options) -> np.ndarray:
    """The full local model S2-S11 per point (Phong shading, S15): depths Z are (..., 1)."""
    return fog_and_saturate(intensity(P, N, V, m, lights, ambient, options), Z, fog, options)


def normalize_image(rgba: np.ndarray) -> np.ndarray:
    """S11, the second remedy: divide the whole image's colour by its largest value, so the maximum is 1.

    Only covered pixels (alpha > 0) count; an image whose maximum is not positive is returned unchanged.
    """
    out = np.array(rgba, dtype=np.float32, copy=True)
    covered = out[..., 3] > 0
    peak = float(out[..., :3][covered].max()) if covered.any() else 0.0
    if peak > 0.0:
        out[..., :3] /= peak
    return out
