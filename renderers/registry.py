"""The render paths by name, each turning a scene description into an RGBA float image and a record:
one registry for the command line, the panel, the sheets and the benchmark.

Each renderer lives in a module of this package and is imported only when it runs, so this registry
(and the sample scripts) work without bpy for the numpy renderers alone.
"""

from __future__ import annotations

import importlib
import importlib.util
from collections.abc import Callable
from dataclasses import dataclass

from ..core import presets, reflection
from .result import Result


@dataclass(frozen=True)
class Option:
    """A keyword option a renderer's run() may take: its meaning and what it allows."""

    meaning: str
    kind: type  # int, float or str
    allowed: tuple  # (lo, hi) for a number, the choices for str

    def parse(self, text: str):
        """The value `text` gives, or ValueError saying what is allowed."""
        if self.kind is str:
            if text not in self.allowed:
                raise ValueError(f"{text!r} is not one of {list(self.allowed)}")
            return text
        try:
            value = self.kind(text)
        except ValueError:
            raise ValueError(f"{text!r} is not {'an integer' if self.kind is int else 'a number'}") from None
        lo, hi = self.allowed
        if not lo <= value <= hi:  # NaN too
            raise ValueError(f"{value} is out of range; allowed [{lo}, {hi}]")
        return value


OPTIONS = {
    "spp": Option("samples per pixel", int, (1, 4096)),
    "depth": Option("ray depth", int, (1, 4096)),
    "rmse": Option(
        "the RMSE to reach against the render's own converged image: adaptive sampling stops there (not with spp)",
        float,
        (1e-4, 1.0),
    ),
    "graphs": Option(
        "node graphs: constant (one per material, for one render) or live (the editable groups)",
        str,
        ("constant", "live"),
    ),
    "spheres": Option(
        "sphere objects: analytic (exact: the node path intersects them in the shader, the Cycles paths make them"
        " Cycles' sphere primitive where no ray starts inside) or tessellated (their segments x rings mesh)",
        str,
        ("analytic", "tessellated"),
    ),
}

EXCLUSIVE = (("spp", "rmse"),)  # a fixed sample count, or a target error that decides the samples: one of them


def conflict(options) -> str | None:
    """Why these options (names) cannot go together, in one line, or None."""
    for a, b in EXCLUSIVE:
        if a in options and b in options:
            return f"{a} ({OPTIONS[a].meaning}) and {b} (a target error) exclude each other: give one"
    return None


def renders_anything(desc) -> str | None:
    """The limits of a renderer that takes every valid description."""
    return None


class CannotRender(ValueError):
    """A scene beyond a renderer's limits, found before or during its run; the message says which limit."""


def refuse(reason: str | None) -> None:
    """A run() meeting a scene beyond its renderer's limits (a caller that did not ask cannot_render first)."""
    if reason:
        raise CannotRender(reason)


def projected_limits(desc) -> str | None:
    """S16a casts each shadow from one light onto one plane: a second light or ground would go unshadowed."""
    if len(desc.lights) != 1:
        return f"S16a projects the shadows from exactly one light; this scene has {len(desc.lights)}"
    grounds = sum(ob.shape == "plane" for ob in desc.objects)
    if grounds != 1:
        return (
            f"S16a projects the shadows onto exactly one ground (an object of shape 'plane'); this scene has {grounds}"
        )
    return None


def eevee_limits(desc) -> str | None:
    """EEVEE has no light node trees: the materials carry one light's term-matching factor (renderers/eevee.py)."""
    if len(desc.lights) != 1:
        return f"the EEVEE shadow-map path is term-matched for exactly one light; this scene has {len(desc.lights)}"
    return None


MITSUBA_INSTALL = "Mitsuba 3 is not installed (an optional extra): `make mitsuba` installs it (docs/mitsuba.md)"


def mitsuba_missing() -> str | None:
    """Why Mitsuba cannot run here, in one line, or None (looked up, not imported)."""
    try:
        return None if importlib.util.find_spec("mitsuba") else MITSUBA_INSTALL
    except ValueError:  # blocked (None in sys.modules), as a test hides it
        return MITSUBA_INSTALL


def mitsuba_limits(desc) -> str | None:
    """The Mitsuba paths (renderers/mitsuba.py): the extra installed, and the textures and models it converts."""
    missing = mitsuba_missing()
    if missing:
        return missing
    for i, ob in enumerate(desc.objects):
        if ob.shape != "plane" and desc.materials[ob.material].checker > 0:
            return f"objects[{i}] is a {ob.shape} with a checker: Mitsuba here checkers planes only"
    for name, m in desc.materials.items():
        for term in reflection.TERMS:
            if reflection.MODELS[getattr(m, term)].mitsuba is None:
                return f"materials[{name!r}].{term} = {getattr(m, term)!r} has no Mitsuba BSDF yet"
    return None


def mitsuba_direct_limits(desc) -> str | None:
    """`mitsuba_limits`, and no Gouraud shading (docs/mitsuba.md): S14 evaluates the model at every vertex,
    some facing away from the viewer, where a BSDF is 0 by definition."""
    gouraud = next((name for name, m in desc.materials.items() if m.shading == "gouraud"), None)
    why = f"materials[{gouraud!r}] is Gouraud shaded (S14): a BSDF is 0 at the vertices facing away (N.V < 0)"
    return mitsuba_limits(desc) or (why if gouraud else None)


def lazy(module: str, function: str) -> Callable[..., Result]:
    """`module`.`function`, imported on the first call (Blender renderers import bpy)."""

    def run(desc, **options) -> Result:
        return getattr(importlib.import_module(f".{module}", __package__), function)(desc, **options)

    run.__qualname__ = run.__name__ = function
    return run


def prepare_blender(threads: int = 0) -> bool:
    """This process ready to render the Blender paths: an empty file with the add-on's data side registered
    where nothing of it is yet (addon/session.py; a Blender session or a test keeps its open file), and each
    render capped at `threads` threads (0: Blender's default). True if it registered here."""
    session = importlib.import_module("..addon.session", __package__)
    registered = session.prepare()
    if threads:
        session.cap_render_threads(threads)
    return registered


@dataclass(frozen=True)
class Renderer:
    name: str
    summary: str
    run: Callable[..., Result]  # run(desc, **options) -> Result
    needs_blender: bool
    options: tuple[str, ...] = ()  # keywords of OPTIONS that run() accepts
    # Why the renderer cannot render a description, in one line, or None: asked before any work (no bpy).
    cannot_render: Callable[..., str | None] = renders_anything


RENDERERS: dict[str, Renderer] = {
    r.name: r
    for r in (
        Renderer(
            "nodes",
            "the local model as node graphs on Cycles' exact emission path",
            lazy("emission", "render_nodes"),
            True,
            ("spp", "graphs", "spheres"),
        ),
        Renderer(
            "reference",
            "the numpy reference: exact spheres, planes and polygons",
            lazy("numeric", "render_reference"),
            False,
        ),
        Renderer(
            "whitted",
            "S18's recursive ray tracer in numpy: shadow, mirror, glass",
            lazy("numeric", "render_whitted"),
            False,
            ("depth", "spp"),
        ),
        Renderer(
            "cycles",
            "Cycles path tracing: term-matched, shadows, bounces",
            lazy("cycles", "path_traced"),
            True,
            ("spp", "depth", "rmse", "spheres"),
        ),
        Renderer(
            "cycles-matched",
            "Cycles direct light, no shadows: the local terms",
            lazy("cycles", "matched"),
            True,
            ("spp", "rmse", "spheres"),
        ),
        Renderer(
            "cycles-local-shadow",
            "the local model with OSL shadow rays (S16b)",
            lazy("local_shadow", "render"),
            True,
        ),
        Renderer(
            "cycles-whitted",
            "Cycles as S18's counterpart: perfect mirror and glass, depth - 1 bounces",
            lazy("cycles", "whitted"),
            True,
            ("depth", "spp", "rmse", "spheres"),
        ),
        Renderer(
            "eevee",
            "EEVEE shadow maps on the term-matched scene (S16b), one light",
            lazy("eevee", "render_eevee"),
            True,
            ("spp",),
            eevee_limits,
        ),
        Renderer(
            "projected-shadow",
            "the local model with planar projected shadows (S16a), one light, one ground",
            lazy("emission", "render_projected"),
            True,
            (),
            projected_limits,
        ),
        Renderer(
            "mitsuba",
            "Mitsuba 3 path tracing of the `cycles` scene: shadows, bounces, occluded ambient, the exact models",
            lazy("mitsuba_path", "path_traced"),
            False,
            ("spp", "depth", "rmse"),
            mitsuba_limits,
        ),
        Renderer(
            "mitsuba-direct",
            "Mitsuba 3 direct light, no shadows: the local terms, one ray through each pixel's centre",
            lazy("mitsuba", "render_direct"),
            False,
            (),
            mitsuba_direct_limits,
        ),
    )
}


def stated_options(renderer: str, options: dict, preset: str | None) -> dict:
    """`options` for `renderer` on `preset`'s scenes: a renderer that may stop by noise, given neither samples
    nor a target, stops at the preset's stated RMSE (Preset.cycles_rmse)."""
    target = presets.PRESETS[preset].cycles_rmse if preset in presets.PRESETS else None
    if target is None or set(options) & set(EXCLUSIVE[0]) or "rmse" not in RENDERERS[renderer].options:
        return options
    return {**options, "rmse": target}
