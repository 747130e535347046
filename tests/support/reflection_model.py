"""One reflection model at a time: its factor pi f (N.L) at given directions, its value at one shading
point, and the slides' three spheres shaded by it alone."""

import numpy as np

from illumination_lab.core import presets
from illumination_lab.core.reflection.directions import Directions
from illumination_lab.core.scene import Light, Scene
from support.directions import UP, Z

COLOUR = np.array([0.8, 0.5, 0.2])  # a term colour k_s O_s with three different channels
ERROR = 1.0e-5  # what the tests allow core/energy.py's albedo: 4 times the worst it measured there
# Behind and above the three spheres: their lit and seen rims have L.V near -1, where Schlick's
# (1 - V.H)^5 lifts F to up to 10 F0 at F0 = 0.04, so a Fresnel comparison is one of substance.
RIM_LIGHT = Light(name="Rim", type="point", location=(0.0, 4.0, 3.0), color=(1.0, 1.0, 1.0))


def factor(model, L, V, params, N=Z):
    """The model's term for a unit colour and a unit light, pi f (N.L) (docs/conventions.md), per direction."""
    L, V = np.broadcast_arrays(np.asarray(L, float), np.asarray(V, float))
    return model.numpy(Directions(np.broadcast_to(N, L.shape), L, V), np.ones(3), params)[..., 0]


def at(model, L, V, n: float, N=UP) -> np.ndarray:
    """The model's value at one shading point, for a unit light and the term colour COLOUR."""
    d = Directions(*(np.array([v], float) for v in (N, L, V)))
    return model.numpy(d, COLOUR, {"n": n})[0]


def three_spheres(
    specular: str, params: list[dict], Os=None, ks: float = 0.8, size=(96, 48), specular_only: bool = True
) -> Scene:
    """The slides' three spheres under their point light (T4's k_a = k_d = 0.4), no saturation (a normalised
    lobe peaks far above 1), each with `specular` at its own parameters and k_s; specular only (no ambient,
    no diffuse) unless told; through the gate, as every entry point reads it."""
    desc = presets.get("phong-n").scene(size)
    desc.options.ambient = desc.options.diffuse = not specular_only
    desc.options.saturation = "none"
    for k, (m, p) in enumerate(zip(desc.materials.values(), params, strict=True)):
        m.specular, m.params, m.ks = specular, dict(p), ks
        m.Os = (Os or [(1.0, 1.0, 1.0)] * 3)[k]
    return Scene.from_dict(desc.to_dict())


def row(specular: str, ns, size=(96, 48)) -> Scene:
    """The phong-n row (T4's k_a, k_d, k_s) with each sphere's specular term by `specular` at its n."""
    return three_spheres(specular, [{"n": float(n)} for n in ns], size=size, specular_only=False)
