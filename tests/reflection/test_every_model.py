"""The properties every reflection model shares, run for each registered model from one parametrised suite
(as Mitsuba 3 runs one small test file per BSDF over a shared harness): reciprocity and the energy bound
as the model declares them (base.ReflectionModel `reciprocal`, `bounded`: checked either way, so a wrong
claim fails), the conventions' edge cases every model keeps (docs/conventions.md), the node graphs against
numpy within the derived bound, and the Cycles counterpart it declares. Each model's own file,
tests/reflection/test_*.py, keeps what is specific to it: its paper's values, its own edge cases, its presets."""

import math

import numpy as np
import pytest

from illumination_lab.core import presets, reflection
from illumination_lab.core.energy import albedo_and_error
from illumination_lab.core.scene import Scene
from illumination_lab.renderers.registry import RENDERERS
from support.cycles import assert_exact_in_cycles
from support.directions import direction
from support.reflection_model import factor
from support.render import assert_within_bound

NAMES = list(reflection.MODELS)  # the built-in models (a test's own registers after collection)
VIEWS = (0.0, 0.5, 1.0, 1.3, 1.5, 1.569)  # theta_v, radians: the energy test's view angles, to 89.9 degrees


def spread(model, k: int) -> dict:
    """Set k (0, 1, 2) of the model's parameters: each at 20 %, 50 %, 80 % of its range, away from its ends;
    a range past 1e3 (an exponent) at its default times k + 1 instead."""
    return {
        p.key: p.min + (p.max - p.min) * (0.2 + 0.3 * k) if p.max < 1e3 else p.default * (k + 1) for p in model.params
    }


def parameter_sets(model, ends: bool = False) -> list[dict]:
    """The three spread sets, and with `ends` each parameter at its least and at its greatest value too."""
    sets = [spread(model, k) for k in range(3)]
    if ends:
        sets += [{p.key: getattr(p, end) for p in model.params} for end in ("min", "max")]
    return sets


def pairs(count: int = 500, seed: int = 11):
    """Random light and view directions above the surface (theta up to 1.55 rad), N = +z."""
    rng = np.random.default_rng(seed)
    return tuple(direction(rng.uniform(0.0, 1.55, count), rng.uniform(0.0, 2 * np.pi, count)) for _ in range(2))


@pytest.mark.parametrize("name", NAMES)
def test_reciprocity_as_the_model_declares_it(name):
    """f(L, V) = f(V, L), f the term over pi (N.L): to 1e-10 of the value or of the lobe's peak (where exp
    underflows to denormals), the float64 rounding of a few dozen operations evaluated in another order
    (docs/conventions.md, Reciprocity), at the spread parameters and each range's ends. A model that
    declares itself not reciprocal must differ by more than that somewhere."""
    model = reflection.MODELS[name]
    L, V = pairs()
    differs = []
    for params in parameter_sets(model, ends=True):
        forward, backward = factor(model, L, V, params) / L[:, 2], factor(model, V, L, params) / V[:, 2]
        same = np.allclose(forward, backward, rtol=1e-10, atol=1e-10 * np.abs(backward).max())
        assert same or not model.reciprocal, params
        differs.append(not same)
    assert model.reciprocal or any(differs)


@pytest.mark.parametrize("name", NAMES)
def test_directional_albedo_is_bounded_as_the_model_declares_it(name):
    """pbrt's energy test, E(V) <= 1.01 at every view angle (its quadrature error added), over the spread
    parameters and each parameter's least value; a model that declares itself unbounded must pass 1.01 by
    more than its error somewhere there."""
    model = reflection.MODELS[name]
    sets = [*parameter_sets(model), {p.key: p.min for p in model.params}]
    widest = 0.0
    for params in sets:
        for theta_v in VIEWS:
            value, error = albedo_and_error(model, params, theta_v)
            assert error < 0.01, (params, theta_v, value, error)
            widest = max(widest, value - error)
            if model.bounded:
                assert value + error <= 1.01, (params, theta_v, value, error)
    assert model.bounded or widest > 1.01, widest


# The conventions' edge cases every model keeps: light and view along N, at 45 degrees, grazing, exactly on
# the horizon and below it, in the plane of incidence both ways and across it.
THETAS = np.radians([0.0, 45.0, 89.9, 90.0, 91.0, 135.0])
AZIMUTHS = np.array([0.0, 0.5 * np.pi, np.pi])


@pytest.mark.parametrize("name", NAMES)
def test_every_model_is_finite_non_negative_and_dark_where_the_light_is_below(name):
    """Finite and >= 0 everywhere, and 0 exactly where N.L <= 0 (docs/conventions.md: "N.L <= 0, no diffuse
    and no highlight from that light"), at every parameter set including each range's ends."""
    model = reflection.MODELS[name]
    t_l, p_l, t_v, p_v = np.meshgrid(THETAS, AZIMUTHS, THETAS, AZIMUTHS, indexing="ij")
    L, V = direction(t_l.ravel(), p_l.ravel()), direction(t_v.ravel(), p_v.ravel())
    L[t_l.ravel() == 0.5 * np.pi, 2] = 0.0  # the horizon exactly: cos(pi / 2) is 6e-17 in float64
    V[t_v.ravel() == 0.5 * np.pi, 2] = 0.0
    for params in parameter_sets(model, ends=True):
        value = factor(model, L, V, params)
        assert np.all(np.isfinite(value)) and np.all(value >= 0.0), params
        assert np.all(value[L[:, 2] <= 0.0] == 0.0), params


def row_of(name: str, sets: list[dict] | None = None) -> Scene:
    """The slides' three spheres (T5's row) with the model on every sphere, at the three spread sets or
    `sets`, its term alone lit (no ambient, no other term), unclamped."""
    model = reflection.MODELS[name]
    desc = presets.get("phong-ks").scene((96, 48))
    desc.options.saturation = "none"
    for term in ("ambient", *reflection.TERMS):
        setattr(desc.options, term, term == model.term)
    for k, key in enumerate(desc.materials):
        swapped = desc.materials[key].with_models(**{model.term: name})
        swapped.params.update(sets[k] if sets else spread(model, k))
        desc.materials = {**desc.materials, key: swapped}
    return Scene.from_dict(desc.to_dict())


@pytest.mark.parametrize("graphs", ["constant", "live"])
@pytest.mark.parametrize("name", NAMES)
def test_the_node_graphs_render_numpy_within_the_derived_bound(bpy, name, graphs):
    desc = row_of(name)
    assert {getattr(m, reflection.MODELS[name].term) for m in desc.materials.values()} == {name}
    assert_within_bound(RENDERERS["nodes"].run(desc, graphs=graphs))
    if graphs == "live":  # each of the model's parameters is a socket of its light group
        labels = {p.label for p in reflection.MODELS[name].params}
        groups = [g for g in bpy.data.node_groups if g.name.startswith("IL Point Light")]
        assert any(labels <= {s.name for s in g.interface.items_tree if s.in_out == "INPUT"} for g in groups)


GLOSSY = {"ShaderNodeBsdfGlossy", "ShaderNodeBsdfAnisotropic"}  # Blender 4.0 on names the Glossy BSDF the latter


@pytest.mark.parametrize("name", NAMES)
def test_cycles_renders_the_declared_counterpart(bpy, name):
    """Each sphere's BSDF is the counterpart's node at the inputs and settings it declares for the sphere's
    parameters; where the counterpart is exact at the model's defaults, one sample per pixel of spheres at
    the defaults lies in bounds.cycles_bound."""
    model = reflection.MODELS[name]
    c = model.counterpart
    desc = row_of(name)
    result = RENDERERS["cycles-matched"].run(desc, spp=1)
    scene = bpy.data.scenes["IL Render"]
    kinds = GLOSSY if c.node in GLOSSY else {c.node}
    for ob in (o for o in scene.objects if o.type == "MESH"):
        m = desc.materials[next(x.material for x in desc.objects if x.name == ob.name)]
        (node,) = (n for n in ob.active_material.node_tree.nodes if n.bl_idname in kinds)
        for key, value in c.inputs(m.params).items():
            if key not in node.inputs:  # this Blender's node lacks it: the counterpart must not claim exactness here
                assert not c.is_exact(m.params, bpy.app.version), (ob.name, key)
                continue
            socket = node.inputs[key]
            if socket.type == "RGBA" and len(value) == 3:  # a colour given as RGB gets alpha 1 (Graph.feed)
                value = (*value, 1.0)
            actual = tuple(socket.default_value) if isinstance(value, tuple) else socket.default_value
            assert actual == pytest.approx(value, rel=1e-6), (ob.name, key)
        for key, value in c.settings.items():
            assert getattr(node, key) == value, (ob.name, key)
    assert math.isfinite(float(result.rgba.max()))
    defaults = {p.key: p.default for p in model.params}
    if c.is_exact(defaults, bpy.app.version):
        desc = row_of(name, [defaults] * 3)
        result = RENDERERS["cycles-matched"].run(desc, spp=1)
        measured = assert_exact_in_cycles(desc, result.passes, result.rgba)
        assert measured["pixels"] > 1000 and measured["share"] < 0.5, measured


def test_a_counterpart_names_the_bounce_kinds_it_scatters_into():
    """Cycles' derived settings open a bounce kind only where some counterpart scatters into it: a kind
    named as a bare string (its letters a set of kinds) or misspelt is refused where the model is declared."""
    glossy = reflection.MODELS["ggx"].counterpart
    for wrong in ("glossy", (), ("diffuse", "shiny")):
        with pytest.raises(ValueError, match="bounce kinds"):
            type(glossy)(glossy.node, wrong, glossy.inputs)
    assert all(set(m.counterpart.scatters) <= set(reflection.base.BOUNCES) for m in reflection.MODELS.values())
