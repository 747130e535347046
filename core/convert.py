"""Material conversion between the slides' model, Blender 2.7x's hardness and the Principled BSDF, fitted
in image space (no bpy; docs/models.md, "Conversion").

A source is rendered on the slides' centre sphere (the three-sphere layout of T4, its camera, its light
at (2, 2, 2) with I_L = 0.8, I_a = 0.5) by the numpy reference; its twin in the target model is rendered on
the same pixels, and Nelder-Mead on the twin's parameters minimises the RMSE between the two clamped
images. The search starts from the closed form and keeps the best image it has seen, so the fitted RMSE is
never above the closed form's. Each result carries max, RMSE and FLIP (core/metrics.py).

Three sources: a slides' material (any specular model with a width: its Blinn exponent n' through the
registry), Blender 2.7x's CookTorr hardness h (1-511) with its specular intensity, and a Principled BSDF
material for the reverse (the slides' Phong). The closed forms: Walter et al. 2007's alpha = sqrt(2 /
(n' + 2)) with Blender's roughness = sqrt(alpha) (the Principled models' Width), the peaks matched at
normal incidence (F0 / (4 alpha^2) against k_s), Base Color = k_d O_d.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import illumination, metrics, reference, reflection
from .camera import view_vectors
from .reflection import phong, principled
from .reflection.translate import phong_exponent
from .scene import Material, Scene
from .vectors import normalize

RESOLUTION = (192, 96)  # the centre sphere about 48 pixels across: enough for the highlight of h = 511
SOURCE_PRESET = "phong-n"  # T4: the slides' layout whose centre sphere the callers render on (core/presets.py)
HARDNESS = (1, 511)  # Blender 2.7x's range of the specular hardness
IOR_MAX = 10.0  # the gate's largest IOR: F0 = (9 / 11)^2
PHONG, PRINCIPLED, PRINCIPLED_GGX = phong.MODEL.name, principled.MODEL.name, principled.MODEL_GGX.name
TWIN = {"kd": 0.0, "ks": 1.0, "specular": PRINCIPLED, "metallic": 0.0, "specular_ior_level": 0.5}
TWIN.update({"specular_tint": 1.0, "diffuse_roughness": 0.0})  # Lambert's diffuse layer, as the slides'


@dataclass(frozen=True)
class Legacy:
    """A Blender 2.7x Blender Internal material: Lambert diffuse (colour times `ref`) and the CookTorr
    specular of hardness `hardness` times `intensity` in `spec_colour`; the world's ambient black (2.7x's
    default), so it has no ambient term."""

    hardness: int
    intensity: float = 0.5
    colour: tuple[float, float, float] = (0.8, 0.8, 0.8)
    ref: float = 0.8
    spec_colour: tuple[float, float, float] = (1.0, 1.0, 1.0)

    def __post_init__(self):
        lo, hi = HARDNESS
        if not (isinstance(self.hardness, int) and lo <= self.hardness <= hi):
            raise ValueError(f"hardness {self.hardness!r} is outside Blender 2.7x's range {lo}-{hi}")
        if not 0.0 <= self.intensity <= 2.0:
            raise ValueError(f"specular intensity {self.intensity!r} is outside Blender 2.7x's range 0-2")


@dataclass(frozen=True)
class Sphere:
    """The pixels the conversion compares: the centre sphere's points, normals and view vectors."""

    scene: Scene
    mask: np.ndarray
    P: np.ndarray
    N: np.ndarray
    V: np.ndarray

    def image(self, I: np.ndarray) -> np.ndarray:
        """RGBA over the sphere's bounding box: the intensities I (one per masked pixel) clamped (S11)."""
        rows, cols = np.nonzero(self.mask)
        box = (slice(rows.min(), rows.max() + 1), slice(cols.min(), cols.max() + 1))
        out = np.zeros((*self.mask.shape, 4))
        out[self.mask, :3] = np.clip(I, 0.0, 1.0)
        out[self.mask, 3] = 1.0
        return out[box]

    def shade(self, m: Material) -> np.ndarray:
        s = self.scene
        return illumination.intensity(self.P, self.N, self.V, m, s.lights, s.ambient, s.options)


def sphere(scene: Scene) -> Sphere:
    """The centre sphere of a three-sphere slide scene: the callers give the preset SOURCE_PRESET at
    RESOLUTION (core/presets.py, which imports this module)."""
    g = reference.geometry(scene)
    mask = g["index"] == [ob.name for ob in scene.objects].index("Centre")
    V, _ = view_vectors(scene.camera, g["P"])
    return Sphere(scene, mask, g["P"][mask], g["N"][mask], V[mask])


def legacy_intensity(s: Sphere, src: Legacy) -> np.ndarray:
    """Blender 2.79's shadeoutput.c: Lambert `ref` colour (N.L) plus CookTorr_Spec, (N.H)^h / (0.1 + N.V)
    where N.H > 0, times the intensity and the specular colour, each times the light, on the lit side."""
    (light,) = s.scene.lights
    L = normalize(np.asarray(light.location) - s.P)
    H = normalize(L + s.V)
    NL = np.sum(s.N * L, axis=-1, keepdims=True)
    NH = np.maximum(np.sum(s.N * H, axis=-1, keepdims=True), 0.0)
    NV = np.maximum(np.sum(s.N * s.V, axis=-1, keepdims=True), 0.0)
    spec = np.power(NH, src.hardness) / (0.1 + NV) * src.intensity * np.asarray(src.spec_colour)
    diffuse = src.ref * np.asarray(src.colour) * np.maximum(NL, 0.0)
    return (diffuse + np.where(NL > 0.0, spec, 0.0)) * np.asarray(light.color)


@dataclass(frozen=True)
class Result:
    """One candidate twin: its material and the residuals of its image against the source's."""

    material: Material
    max_abs: float
    rmse: float
    flip: float

    @property
    def params(self) -> dict:
        return _summary(self.material)


@dataclass(frozen=True)
class Conversion:
    source: dict
    closed: Result
    fitted: Result


def _summary(m: Material) -> dict:
    if m.specular in (PRINCIPLED, PRINCIPLED_GGX):
        keys = ("roughness", "eta", "metallic")
        return {"base_color": tuple(m.Os), **{k: m.params[k] for k in keys}}
    return {"kd": m.kd, "ks": m.ks, "n": m.params["n"], "Od": tuple(m.Od), "Os": tuple(m.Os)}


def _result(s: Sphere, source: np.ndarray, m: Material) -> Result:
    a, b = s.image(source), s.image(s.shade(m))
    e = metrics.errors(a, b)
    return Result(m, e["max_abs"], e["rmse"], metrics.flip(a, b))


def nelder_mead(f, x0: np.ndarray, step: float = 0.15, iterations: int = 160) -> np.ndarray:
    """The simplex minimiser of Nelder and Mead (1965) with the usual coefficients, on the unit box (f
    sees x clipped to [0, 1]); returns the best point seen."""
    n = len(x0)
    simplex = [np.asarray(x0, float)] + [np.asarray(x0, float) + step * np.eye(n)[i] for i in range(n)]
    simplex = [np.clip(x, 0.0, 1.0) for x in simplex]
    values = [f(x) for x in simplex]
    for _ in range(iterations):
        order = np.argsort(values)
        simplex, values = [simplex[i] for i in order], [values[i] for i in order]
        centre = np.mean(simplex[:-1], axis=0)
        reflected = np.clip(centre + (centre - simplex[-1]), 0.0, 1.0)
        fr = f(reflected)
        if fr < values[0]:
            expanded = np.clip(centre + 2.0 * (centre - simplex[-1]), 0.0, 1.0)
            fe = f(expanded)
            simplex[-1], values[-1] = (expanded, fe) if fe < fr else (reflected, fr)
        elif fr < values[-2]:
            simplex[-1], values[-1] = reflected, fr
        else:
            contracted = centre + 0.5 * (simplex[-1] - centre)
            fc = f(contracted)
            if fc < values[-1]:
                simplex[-1], values[-1] = contracted, fc
            else:  # shrink towards the best
                simplex = [simplex[0]] + [simplex[0] + 0.5 * (x - simplex[0]) for x in simplex[1:]]
                values = [values[0]] + [f(x) for x in simplex[1:]]
    return simplex[int(np.argmin(values))]


def _fit(s: Sphere, source: np.ndarray, twin, x0: np.ndarray) -> Result:
    """The twin of least RMSE from x0 (the closed form's point on the unit box): never worse than x0."""
    target = np.clip(source, 0.0, 1.0)

    def rmse(x):
        return float(np.sqrt(np.mean((np.clip(s.shade(twin(np.clip(x, 0.0, 1.0))), 0.0, 1.0) - target) ** 2)))

    best = nelder_mead(rmse, x0)
    return _result(s, source, twin(np.clip(best if rmse(best) <= rmse(x0) else x0, 0.0, 1.0)))


# -- to the Principled BSDF: x = (roughness, IOR's place in [1, IOR_MAX], Base Color) -------------------


def ior_of_f0(f0: float) -> float:
    root = math.sqrt(min(max(f0, 0.0), ((IOR_MAX - 1.0) / (IOR_MAX + 1.0)) ** 2))
    return (1.0 + root) / (1.0 - root)


def closed_principled(blinn: float, peak: float, diffuse) -> tuple[float, float, np.ndarray]:
    """(roughness, IOR, Base Color): the Principled Width's roughness for the Blinn exponent (Walter's
    alpha, r = sqrt(alpha)); the F0 whose GGX peak at normal incidence, F0 D(1) pi / 4 = F0 / (4 alpha^2),
    alpha = r^2, is the source's `peak`; the diffuse."""
    r = reflection.from_blinn(PRINCIPLED, blinn)
    return r, ior_of_f0(4.0 * r**4 * peak), np.clip(diffuse, 0.0, 1.0)


def sources() -> tuple[str, ...]:
    """The specular models a slides' material converts from: those with a width, but a Principled BSDF."""
    return tuple(name for name in reflection.widths() if name not in (PRINCIPLED, PRINCIPLED_GGX))


def to_principled(source: Material | Legacy, scene: Scene) -> Conversion:
    """The Principled twin of a slides' material or a Blender 2.7x hardness, closed form and fitted, on the
    centre sphere of `scene`."""
    s = sphere(scene)
    if isinstance(source, Legacy):
        image = legacy_intensity(s, source)
        blinn, peak = float(source.hardness), source.intensity * max(source.spec_colour) / 1.1  # N.V = 1
        diffuse, ambient = source.ref * np.asarray(source.colour), {"ka": 0.0}
        described = {"hardness": source.hardness, "intensity": source.intensity}
    else:
        if source.specular not in sources():
            raise ValueError(
                f"specular model {source.specular!r} is no slides' model with a width to convert; one of "
                + ", ".join(sources())
            )
        image = s.shade(source)
        key = reflection.widths()[source.specular].param
        blinn = reflection.blinn_of(source.specular, source.params[key])
        peak, diffuse = source.ks * max(source.Os), source.kd * np.asarray(source.Od)
        ambient = {"ka": source.ka, "Od": tuple(source.Od)}
        described = {"kd": source.kd, "ks": source.ks, key: source.params[key], "Od": tuple(source.Od)}

    def twin(x):
        ior = 1.0 + x[1] * (IOR_MAX - 1.0)
        base = tuple(float(c) for c in x[2:])
        return Material(**ambient, **TWIN, roughness=float(max(x[0], 0.01)), eta=ior, Os=base)

    r, ior, base = closed_principled(blinn, peak, diffuse)
    x0 = np.array([r, (ior - 1.0) / (IOR_MAX - 1.0), *base])
    return Conversion(described, _result(s, image, twin(x0)), _fit(s, image, twin, x0))


# -- the reverse, to the slides' Phong: x = (log n's place, k_d, k_s O_s) -------------------------------

N_RANGE = (0.5, 4000.0)  # the exponents the reverse searches (log-spaced onto [0, 1])


def _n_of(x: float) -> float:
    return math.exp(math.log(N_RANGE[0]) + x * math.log(N_RANGE[1] / N_RANGE[0]))


def _x_of(n: float) -> float:
    return (math.log(min(max(n, N_RANGE[0]), N_RANGE[1])) - math.log(N_RANGE[0])) / math.log(N_RANGE[1] / N_RANGE[0])


def to_slides(source: Material, scene: Scene) -> Conversion:
    """The slides' Phong twin of a Principled material: k_a and O_d kept (its ambient), k_d, k_s, n, O_s
    closed form and fitted. The closed form inverts the forward one: n' of the Principled Width (alpha =
    r^2, n' = 2 / alpha^2 - 2), n = phong_exponent(n'); k_s O_s the peak (m c + (1 - m) F0) / (4 alpha^2);
    k_d O_d the (1 - m) c."""
    if source.specular not in (PRINCIPLED, PRINCIPLED_GGX):
        raise ValueError(f"material's specular model is {source.specular!r}, not a Principled BSDF")
    s = sphere(scene)
    image = s.shade(source)
    p, c = source.params, np.asarray(source.Os) * source.ks
    alpha = max(p["roughness"], 0.01) ** 2
    q = (p["eta"] - 1.0) / (p["eta"] + 1.0)
    f0 = min(q * q * 2.0 * p["specular_ior_level"], 1.0)
    peak = np.clip((p["metallic"] * c + (1.0 - p["metallic"]) * f0) / (4.0 * alpha * alpha), 0.0, 1.0)
    Od = np.asarray(source.Od)
    kd = float(np.clip(np.dot((1.0 - p["metallic"]) * c, Od) / max(np.dot(Od, Od), 1e-12), 0.0, 1.0))

    def twin(x):
        ks = float(max(x[2:]))
        Os = tuple(float(v / ks) for v in x[2:]) if ks > 0.0 else (1.0, 1.0, 1.0)
        return Material(ka=source.ka, Od=tuple(source.Od), kd=float(x[1]), ks=ks, Os=Os, specular=PHONG, n=_n_of(x[0]))

    x0 = np.array([_x_of(phong_exponent(reflection.blinn_of(source.specular, max(p["roughness"], 0.01)))), kd, *peak])
    described = {"roughness": p["roughness"], "eta": p["eta"], "metallic": p["metallic"], "base_color": tuple(c)}
    return Conversion(described, _result(s, image, twin(x0)), _fit(s, image, twin, x0))
