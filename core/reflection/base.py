"""What a reflection model is: one term's law of reflection (S4-S6), written once in numpy and once as
node arithmetic, with its parameters, its Cycles counterpart and the presets that show it (no bpy).

A model gives the colour one light of unit intensity reflects towards the viewer through its term,
given the term's colour (k_d O_d for diffuse, k_s O_s for specular) and the material's parameters:
the slides' sum (core/illumination.py, nodes/formulas.py) multiplies it by f_at, the spot factor and
I_L, and adds the terms and lights up.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

from ..parameters import Param

TERMS = ("diffuse", "specular")  # the terms a reflection model fills, in the order they are summed
BOUNCES = ("diffuse", "glossy")  # the kinds of ray a counterpart's scattering starts in a path tracer

# The exponent of the Phong family (phong, blinn-phong and their normalised forms): one Param, so that a
# material keeps its n when its specular model changes between them.
EXPONENT = Param(
    "n", "Shininess n", 20.0, 0.0, 1.0e6, "The specular exponent n of (R.V)^n or (N.H)^n; larger is a smaller highlight"
)


@dataclass(frozen=True)
class Counterpart:
    """The Cycles BSDF that stands for a model in the ray-traced paths (nodes/bsdf.py builds it).

    Under the convention I = I_L pi f (N.L) (docs/conventions.md), a BSDF node of colour C computes
    C f (N.L); `exact` says whether f is the model's own BRDF, else `note` says what the mapping keeps.
    """

    node: str  # the shader node's bl_idname
    scatters: tuple[str, ...]  # the bounce kinds its rays are in a path tracer: "diffuse", "glossy" or both
    inputs: Callable[[dict], dict]  # the material's parameters -> the node's input values
    settings: dict = field(default_factory=dict)  # node properties, e.g. {"distribution": "BECKMANN"}
    exact: bool | Callable[[dict], bool] = False  # or, for the parameters, whether it is exact there
    note: str = ""
    blender: tuple[tuple[int, int], ...] = ()  # the versions whose kernel it is exact on; () for every one
    # The registered model and its parameters whose own BRDF the node computes at these parameters, where not
    # exact (a test's expected value: that model's numpy); None: this model's own, where it is exact
    twin: Callable[[dict], tuple[str, dict]] | None = None

    def __post_init__(self):
        if isinstance(self.scatters, str) or not self.scatters or not set(self.scatters) <= set(BOUNCES):
            raise ValueError(f"scatters {self.scatters!r}: give a tuple of the bounce kinds {BOUNCES}")

    def is_exact(self, params: dict, blender: tuple[int, ...] | None = None) -> bool:
        """Exact at these parameters, on Blender `blender` (major, minor, ...) where given."""
        if self.blender and blender is not None and tuple(blender[:2]) not in self.blender:
            return False
        return self.exact(params) if callable(self.exact) else self.exact

    @classmethod
    def glossy(cls, distribution: str, roughness: Callable[[dict], float], note: str, exact=False) -> Counterpart:
        """Cycles' Glossy BSDF with this microfacet distribution ("BECKMANN", "GGX"); `roughness` maps the
        material's parameters to its Roughness input (Cycles squares it into alpha). Its twin is the
        microfacet model of that distribution (beckmann, ggx) at that roughness and F0 = 1: no Fresnel."""
        return cls(
            "ShaderNodeBsdfGlossy",
            ("glossy",),
            lambda params: {"Roughness": roughness(params)},
            {"distribution": distribution},
            exact,
            note,
            twin=lambda params: (distribution.lower(), {"roughness": roughness(params), "f0": 1.0}),
        )


@dataclass(frozen=True)
class Width:
    """How a specular model's highlight width is compared with other models' (core/reflection/translate.py,
    core/fitting.py, core/lobes.py, the models sheet, Match With Model, the ladder preset).

    The common currency is the Blinn exponent n' of (N.H)^n': `to_blinn` takes the width parameter there,
    `from_blinn` back, so any two models with a width map onto each other.
    """

    param: str  # the key of the parameter that sets the width
    to_blinn: Callable[[float], float]  # the parameter's value -> n'
    from_blinn: Callable[[float], float]  # n' -> the parameter's value
    search: tuple[float, float]  # where the fit looks (a grid in log, so both > 0)
    header: str  # a short name: the models sheet's column title, the ladder sphere's name
    rung: int | None = None  # its place in the ladder of matched widths (ascending); None: not on it
    mirror: bool = False  # whether 0 is a mirror's delta lobe, which has no n'


@dataclass(frozen=True)
class Showcase:
    """What the pictures of docs/models.md show of a model (samples/models.py: the energy audit and the
    parameter translation)."""

    family: str  # the albedo panel it is drawn in (the panels in order of their first model, specular first)
    albedo: tuple[dict, ...] = ({},)  # the parameters of its albedo curves, over the defaults (F0 = 1)
    furnace: dict | None = None  # its white furnace sphere's parameters, its term at k = 1; None: no sphere
    t6: dict | None = None  # its parameters in a furnace sphere of T6's k_d 0.8 + k_s 0.7, a sum past 1
    translate: tuple[float, ...] = ()  # its width parameter's values the translation table starts from


@dataclass(frozen=True)
class Edges:
    """Where a model's lobe steps or kinks: on circles of these angular radii about an axis, so that the
    albedo quadrature (core/energy.py) integrates in rings about that axis, split at each circle."""

    axis: str  # "normal": about N; "mirror": about the viewer's mirror direction 2 (N.V) N - V
    angles: Callable[[dict], tuple[float, ...]]  # the material's parameters -> the circles' radii (radians)


@dataclass(frozen=True)
class SphereRow:
    """A preset of spheres side by side (left to right) under one point light, by default the slides' at
    (2, 2, 2), as the slides' tables T2-T5 are: core/presets.py turns it into a scene (three spheres as
    the slides' tables, or any number in a row the camera backs away to fit)."""

    name: str
    slide: str  # the slide or paper it reproduces
    title: str
    summary: str  # one line: the tooltip
    materials: tuple[dict, ...]  # one Material's keyword values per sphere
    light: float = 0.8  # I_L
    ambient: float = 0.5  # I_a
    terms: tuple[str, ...] = ("ambient", "diffuse", "specular")
    names: tuple[str, ...] = ()  # the spheres' names, left to right (default: Left, Centre, Right)
    light_at: tuple[float, float, float] = (2.0, 2.0, 2.0)  # in the slides' frame: y up, the viewer towards +z
    # Its place in the slide deck (core/presets.py SLIDES, make demo): right after the scene of this name;
    # None: not in the deck, among the further presets
    deck_after: str | None = None


@dataclass(frozen=True)
class ReflectionModel:
    name: str  # what a material's `diffuse` or `specular` names
    term: str  # "diffuse" or "specular"
    title: str
    source: str  # the slide or the paper whose formula it computes
    params: tuple[Param, ...]  # its own parameters, beyond the term's colour
    numpy: Callable  # (directions, colour (..., 3), params {key: value}) -> (..., 3)
    nodes: Callable  # (graph, directions, colour, params {key: socket or constant}) -> colour operand
    counterpart: Counterpart
    presets: tuple[SphereRow, ...] = ()
    width: Width | None = None  # a specular model whose highlight has a width to match
    showcase: Showcase | None = None  # what the doc pictures show of it; None: nothing
    edges: Edges | None = None  # where its lobe steps or kinks, for the albedo quadrature; None: nowhere
    # What its term claims as a BRDF's pi f (N.L) (tests/reflection/test_every_model.py checks both,
    # either way):
    reciprocal: bool = True  # f(L, V) = f(V, L); the slides' (R.V)^n and (N.H)^n, without N.L, are not
    bounded: bool = True  # its directional albedo stays at most 1 over its parameters' range
    # Its BRDF as a Mitsuba 3 plugin (renderers/mitsuba.py): (params, the term's colour as a Mitsuba texture
    # dict) -> the plugin's dict for mi.load_dict, a BSDF whose eval f cos is the term over pi; the model file
    # imports mitsuba only when called (the caller has set the variant). None: no Mitsuba BSDF yet.
    mitsuba: Callable[[dict, tuple], dict] | None = None
