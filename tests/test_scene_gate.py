"""The gate (core.scene, Scene.from_dict) against malformed descriptions: Hypothesis mutations of the
presets' descriptions raise only one-line SceneErrors or render finite, and each gate a search once
falsified answers in one line. `make stress` draws many more (STRESS=1)."""

import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from illumination_lab.core import reference
from illumination_lab.core.scene import Scene, SceneError
from support.mutations import BASES, json_paths, mutate, value_at
from support.stress import STRESS

json_values = st.recursive(
    st.none() | st.booleans() | st.integers(-(10**400), 10**400) | st.floats(allow_nan=True) | st.text(max_size=8),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=8), inner, max_size=4),
    max_leaves=12,
)
# Where a value is a number or a name, its edges half the time: zero and subnormal lengths, integers past
# float64 and past 400 digits, and names Blender cannot keep.
EDGE_VALUES = {
    "number": st.sampled_from([0, -0.0, 5e-324, 1e-300, -1e-300, 1e-5, 2**64, 10**400, -(10**400)]),
    "text": st.sampled_from(["", "\x00", "\ud800", "\n", "\u00e9" * 40, "Left", "Light", "left"]),
}


def mutations(name: str):
    def change(path):
        old = value_at(BASES[name], path)
        kind = "text" if isinstance(old, str) else "number" if isinstance(old, int | float) else None
        values = st.one_of(EDGE_VALUES[kind], json_values) if kind and not isinstance(old, bool) else json_values
        return st.tuples(st.just(name), st.just(path), st.sampled_from(["replace", "drop", "add"]), values)

    return st.sampled_from(list(json_paths(BASES[name]))).flatmap(change)


def one_line_error(err: SceneError) -> str:
    text = str(err)
    assert text and len(text) < 400 and "\n" not in text, text
    return text


@settings(max_examples=2000 if STRESS else 400, derandomize=True, deadline=None)
@given(change=st.sampled_from(list(BASES)).flatmap(mutations))
def test_malformed_scene_descriptions_raise_only_scene_errors(change):
    """Whatever is wrong with a description, the gate answers with a one-line SceneError naming what, never
    another exception, and what it accepts renders in the reference without NaN and without a floating-point
    warning: a division by zero means garbage got through even where the image comes out finite (a zero
    camera axis rendered black)."""
    name, path, how, value = change
    try:
        desc = Scene.from_dict(mutate(BASES[name], path, how, value))
    except SceneError as err:
        one_line_error(err)
        return
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        assert np.isfinite(reference.render(desc)).all()


SHEARED = [[1.0, 0.5, 0.0, 0.0], [0.0, 0.0, -1.0, -10.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]]
SINGULAR = [[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, -10.0], [0.0, 1.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]]
# What the gate let through before, each found by a search of millions of targeted mutations (every JSON
# type at every path of three presets, pairs and triples of them): (id, path, how, value, the message).
FALSIFIERS = [
    (
        "segments = 10**400: the stress failure, a message of 460 characters",
        ("objects", 0, "segments"),
        "replace",
        10**400,
        "objects[0].segments = an integer of about 401 digits is out of range; allowed [3, 4096]",
    ),
    ("rings = -10**400", ("objects", 1, "rings"), "replace", -(10**400), "objects[1].rings = -an integer of about 401"),
    (
        "an integer past repr's 4300 digits: ValueError",
        ("camera", "fov_x"),
        "replace",
        10**5000,
        "camera.fov_x = an integer of about 5001 digits is out of range",
    ),
    ("the same inside a vector", ("lights", 0, "color"), "replace", [1, 10**5000, 1], "lights[0].color[1] = an int"),
    ("the same inside a list", ("ambient",), "replace", [[10**5000]], "ambient: expected 3 numbers, got [[an integer"),
    (
        "a subnormal checker square: the reference divided by it to inf, then NaN",
        ("materials", "left", "checker"),
        "replace",
        5e-324,
        "materials['left'].checker = 4.94066e-324: 0 (no checker) or a square's side in [0.0001, 1000]",
    ),
    (
        "a zero camera axis: rendered black",
        ("camera", "matrix_world", 0, 0),
        "replace",
        0,
        "camera.matrix_world: column 0 (the camera's x axis) has length 0",
    ),
    ("a subnormal camera axis", ("camera", "matrix_world", 0, 0), "replace", 1e-300, "has length 1e-300; at least"),
    ("a sheared camera", ("camera", "matrix_world"), "replace", SHEARED, "x and y axes (columns 0, 1) are not perpen"),
    (
        "a singular camera",
        ("camera", "matrix_world"),
        "replace",
        SINGULAR,
        "y and z axes (columns 1, 2) are not perpen",
    ),
    (
        "a projective last row",
        ("camera", "matrix_world", 3),
        "replace",
        [0, 0, 0, 0],
        "camera.matrix_world[3] = [0.0, 0.0, 0.0, 0.0]: the last row of a placement is [0, 0, 0, 1]",
    ),
    ("an empty object name", ("objects", 0, "name"), "replace", "", "objects[0].name: expected a printable name"),
    ("a NUL in a light name", ("lights", 0, "name"), "replace", "L\x00", "lights[0].name: expected a printable name"),
    ("a lone surrogate", ("objects", 2, "name"), "replace", "\ud800", "objects[2].name: expected a printable name"),
    ("80 bytes: Blender 4.2 cuts to 63", ("objects", 0, "name"), "replace", "\u00e9" * 40, "(at most 63 bytes)"),
    ("a light named as an object", ("lights", 0, "name"), "replace", "Left", "lights[0].name = 'Left' is taken by obj"),
    ("a light repeated", ("lights", 0), "add", BASES["shadows"]["lights"][0], "lights[1].name = 'Light' is taken by"),
    ("an empty material name", ("materials",), "replace", {"": {}}, "materials: key '': expected a printable name"),
    ("a material key not text", ("materials",), "replace", {1: {}}, "materials: key 1: expected a printable name"),
    (
        "60 unknown keys of 200 characters",
        ("options",),
        "replace",
        {f"{k:03d}" * 67: 0 for k in range(60)},
        "options: unknown key(s) ['000000",
    ),
]


@pytest.mark.parametrize(
    ("path", "how", "value", "message"), [f[1:] for f in FALSIFIERS], ids=[f[0] for f in FALSIFIERS]
)
def test_each_falsified_gate_now_answers_one_line(path, how, value, message):
    with pytest.raises(SceneError) as err:
        Scene.from_dict(mutate(BASES["shadows"], path, how, value))
    assert message in one_line_error(err.value)


def test_drop_and_add_change_lists_too():
    """The hypothesis mutations reach inside vectors, matrix rows and the lists of objects and lights."""
    base = BASES["shadows"]
    assert mutate(base, ("objects", 1), "drop")["objects"] == [base["objects"][i] for i in (0, 2, 3)]
    assert mutate(base, ("camera", "matrix_world", 3, 0), "add", 7)["camera"]["matrix_world"][3] == [0, 0, 0, 1, 7]
    assert len(mutate(base, ("lights", 0), "add", {})["lights"]) == 2
    assert ("camera", "matrix_world", 2, 3) in set(json_paths(base))
    with pytest.raises(SceneError, match=r"camera.matrix_world\[1\]: expected 4 numbers"):
        Scene.from_dict(mutate(base, ("camera", "matrix_world", 1, 0), "drop"))
