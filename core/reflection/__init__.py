"""The reflection models, one file each; a material picks one per term (core/scene.py Material).

A new model is a file here holding a `MODEL` (base.ReflectionModel) and one line below. Everything
else reads this registry: the scene validator, the numpy sum (core/illumination.py), the node groups'
sockets and formulas, the Cycles counterparts, the presets, the panel.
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
    ward,
)
from .base import TERMS, ReflectionModel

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
        principled.MODEL,
        principled.MODEL_GGX,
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
