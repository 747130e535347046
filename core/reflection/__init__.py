"""The reflection models, one file each; a material picks one per term (core/scene.py Material).

A new model is a file here holding a `MODEL` (base.ReflectionModel) and one line below. Everything
else reads this registry: the scene validator, the numpy sum (core/illumination.py), the node groups'
sockets and formulas, the Cycles counterparts, the presets, the panel, and through the widths the models
declare, the comparisons (Match With Model, the fit, the models sheet, the lobes, the ladder).
"""

from __future__ import annotations

from ..parameters import Param
from . import (
    beckmann,
    blinn_phong,
    blinn_phong_normalized,
    ggx,
    lambert,
    oren_nayar,
    oren_nayar_cycles,
    phong,
    phong_normalized,
    principled,
    toon,
    ward,
    ward_1992,
)
from .base import TERMS, ReflectionModel, Width

DEFAULT = {"diffuse": "lambert", "specular": "phong"}
MODELS: dict[str, ReflectionModel] = {
    m.name: m
    for m in (
        lambert.MODEL,
        oren_nayar.MODEL,
        oren_nayar_cycles.MODEL,
        phong.MODEL,
        blinn_phong.MODEL,
        phong_normalized.MODEL,
        blinn_phong_normalized.MODEL,
        beckmann.MODEL,
        ggx.MODEL,
        ward.MODEL,
        ward_1992.MODEL,
        *toon.MODELS,
        *principled.MODELS,
    )
}


def of_term(term: str) -> dict[str, ReflectionModel]:
    return {name: m for name, m in MODELS.items() if m.term == term}


def register(model: ReflectionModel) -> None:
    """Add a model at run time (a test's throwaway model); its parameters must not clash with others'."""
    if model.term not in TERMS:
        raise ValueError(f"model {model.name!r}: term {model.term!r} is not one of {list(TERMS)}")
    for other in MODELS.values():
        for p in model.params:
            q = next((q for q in other.params if q.key == p.key), None)
            if q is not None and q != p:
                raise ValueError(f"model {model.name!r}: parameter {p.key!r} differs from {other.name!r}'s")
    MODELS[model.name] = model


def unregister(name: str) -> None:
    del MODELS[name]


def params_of(diffuse: str, specular: str) -> dict[str, Param]:
    """The parameters of a material's two models, by key, in model order."""
    return {p.key: p for name in (diffuse, specular) for p in MODELS[name].params}


def every_param() -> dict[str, Param]:
    """Every registered model's parameters, by key (the keys a sweep or an override may name)."""
    return {p.key: p for m in MODELS.values() for p in m.params}


# -- comparison: the models that declare a width (base.Width), and the closed-form maps between them ----


def widths() -> dict[str, Width]:
    """The registered models that declare a width, in registry order: those Match and the fit offer."""
    return {name: m.width for name, m in MODELS.items() if m.width is not None}


def ladder() -> tuple[str, ...]:
    """The models on the ladder, in their rungs' order: the models sheet's columns, the fit's table, the
    model-ladder preset's spheres."""
    on = {name: w.rung for name, w in widths().items() if w.rung is not None}
    return tuple(sorted(on, key=on.get))


def _width(model: str) -> Width:
    known = widths()
    if model not in known:
        raise ValueError(f"{model!r} has no width to translate; models with one: {', '.join(known)}")
    return known[model]


def blinn_of(model: str, value: float) -> float:
    """The Blinn exponent n' of `model`'s width parameter at `value`."""
    width = _width(model)
    if width.mirror and value <= 0.0:
        raise ValueError(f"{model} at {width.param} = {value:g} is a mirror: it has no exponent to translate")
    return width.to_blinn(value)


def from_blinn(model: str, blinn: float) -> float:
    """`model`'s width parameter for the Blinn exponent n'."""
    return _width(model).from_blinn(blinn)


def closed_form(source: str, value: float, target: str) -> float:
    """The closed-form map: `target`'s width parameter for `source`'s at `value`, through n'."""
    return from_blinn(target, blinn_of(source, value))
