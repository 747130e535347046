"""Scene descriptions: validation messages, JSON round trips, and the presets' values against docs/lecture.md."""

import itertools
import json

import pytest

from illumination_lab.core import presets
from illumination_lab.core.scene import Scene, SceneError


def base() -> dict:
    return presets.get("rgb").scene((64, 32)).to_dict()


@pytest.mark.parametrize("name", list(presets.PRESETS))
def test_preset_round_trips_through_json(name):
    text = json.dumps(presets.get(name).scene((40, 20)).to_dict())
    assert json.dumps(Scene.from_dict(json.loads(text)).to_dict()) == text


@pytest.mark.parametrize(
    ("path", "value", "message"),
    [
        (("materials", "left", "ka"), 1.5, "materials['left'].ka = 1.5 is out of range; allowed [0, 1]"),
        (("materials", "left", "n"), -1, "materials['left'].n = -1 is out of range; allowed [0, 1e+06]"),
        (("materials", "left", "kd"), "0.4", "materials['left'].kd: expected a number, got '0.4'"),
        (("materials", "left", "Od"), [1, 0], "materials['left'].Od: expected 3 numbers, got [1, 0]"),
        (("lights", 0, "type"), "area", "lights[0].type = 'area' is not one of ['point', 'directional', 'spot']"),
        (("lights", 0, "c1"), float("nan"), "lights[0].c1 = nan is out of range; allowed [0, 1e+06]"),
        (("camera", "resolution"), [0, 10], "camera.resolution[0] = 0 is out of range; allowed [1, 8192]"),
        (("options", "saturation"), "wrap", "options.saturation = 'wrap' is not one of ['clamp', 'normalize', 'none']"),
        (("fog", "s_b"), 2.0, "fog.s_b = 2.0 is out of range; allowed [0, 1]"),
        (("objects", 0, "material"), "gold", "objects[0].material = 'gold' names no entry of materials"),
    ],
)
def test_bad_values_name_parameter_value_and_range(path, value, message):
    d = base()
    target = d
    for key in path[:-1]:
        target = target[key]
    target[path[-1]] = value
    with pytest.raises(SceneError) as err:
        Scene.from_dict(d)
    assert message in str(err.value)


def test_unknown_keys_are_rejected():
    d = base()
    d["materials"]["left"]["shine"] = 3
    with pytest.raises(SceneError, match=r"unknown key\(s\) \['shine'\]"):
        Scene.from_dict(d)


def test_render_record_keys_are_accepted():
    d = {**base(), "render_seconds": 0.5, "renderer": "nodes", "preset": "rgb"}
    assert Scene.from_dict(d).to_dict() == Scene.from_dict(base()).to_dict()


# The slide tables, transcribed from docs/lecture.md T1-T6 (left, centre, right).
SLIDES = {
    "ambient": {"Ia": 1.0, "IL": None, "ka": (0.4, 0.8, 0.6), "kd": None, "ks": None, "n": None},
    "diffuse-ka": {"Ia": 0.5, "IL": 0.8, "ka": (0.4, 0.8, 0.6), "kd": (0.4,) * 3, "ks": None, "n": None},
    "diffuse-kd": {"Ia": 0.5, "IL": 0.8, "ka": (0.4,) * 3, "kd": (0.4, 0.8, 0.6), "ks": None, "n": None},
    "phong-n": {"Ia": 0.5, "IL": 0.8, "ka": (0.4,) * 3, "kd": (0.4,) * 3, "ks": (0.8,) * 3, "n": (20, 5, 40)},
    "phong-ks": {"Ia": 0.5, "IL": 0.8, "ka": (0.4,) * 3, "kd": (0.4,) * 3, "ks": (0.4, 0.8, 0.6), "n": (5, 5, 5)},
    "rgb": {"Ia": 0.5, "IL": 0.8, "ka": (0.4,) * 3, "kd": (0.8,) * 3, "ks": (0.7,) * 3, "n": (20, 5, 40)},
}


@pytest.mark.parametrize("name", list(SLIDES))
def test_presets_match_the_slide_tables(name):
    want = SLIDES[name]
    desc = presets.get(name).scene()
    mats = [desc.materials[o.material] for o in sorted(desc.objects, key=lambda o: o.center[0])]
    assert desc.ambient == (want["Ia"],) * 3
    if want["IL"] is None:
        assert not desc.options.diffuse and not desc.options.specular
    else:
        (light,) = desc.lights
        assert light.color == (want["IL"],) * 3
        assert light.location == (2.0, -2.0, 2.0)  # slide (2, 2, 2) with y up, viewer at +z
    assert tuple(m.ka for m in mats) == want["ka"]
    for key in ("kd", "ks", "n"):
        if want[key] is not None:
            assert tuple(getattr(m, key) for m in mats) == want[key]
    assert desc.options.specular == (want["ks"] is not None)


def test_rgb_colours_follow_t6():
    desc = presets.get("rgb").scene()
    mats = [desc.materials[o.material] for o in sorted(desc.objects, key=lambda o: o.center[0])]
    assert [m.Od for m in mats] == [(0.0, 1.0, 0.0), (1.0, 0.0, 0.0), (0.0, 0.0, 1.0)]
    assert all(m.Os == (1.0, 1.0, 1.0) for m in mats)


def test_three_unit_spheres_apart_and_in_view():
    desc = presets.get("ambient").scene()
    xs = sorted(o.center[0] for o in desc.objects)
    assert all(o.radius == 1.0 for o in desc.objects)
    assert min(b - a for a, b in itertools.pairwise(xs)) > 2.0  # centres more than a diameter apart
