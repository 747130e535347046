"""Parameter translation: the closed-form maps (core/reflection/translate.py) from their definitions, and
the fitted maps (core/fitting.py) leaving less than the closed forms, on the lobes they fit and on a
rendered image they never saw."""

import itertools
import math

import numpy as np
import pytest

from illumination_lab.core import fitting, presets, reference, reflection
from illumination_lab.core.lobes import Lobe
from illumination_lab.core.reflection import translate
from illumination_lab.core.scene import Scene

# The ladder at Phong n = 20's width (core/presets.py model-ladder), one source per model.
SOURCES = {m.specular: Lobe(m.specular, m.params) for m in presets.get("model-ladder").scene((8, 4)).materials.values()}
LADDER = reflection.ladder()


@pytest.mark.parametrize("blinn", [2.5, 10.0, 80.7, 1.0e4])
def test_phong_exponent_has_the_half_width_it_says(blinn):
    """(N.H)^n' halves at theta_H = acos(2^(-1/n')); the mirror's angle is twice that in the plane of
    incidence, where (R.V)^n must halve: n = ln(1/2) / ln(cos(2 theta_H))."""
    theta_h = math.acos(2.0 ** (-1.0 / blinn))
    assert translate.phong_exponent(blinn) == pytest.approx(math.log(0.5) / math.log(math.cos(2 * theta_h)), rel=1e-9)
    assert translate.blinn_exponent(translate.phong_exponent(blinn)) == pytest.approx(blinn, rel=1e-9)
    assert translate.phong_exponent(2.0) == 0.0 == translate.phong_exponent(1.0)  # blinn_exponent(0) = 2


def test_the_microfacet_inverses_and_the_half_maximum_of_ggx():
    for n in (0.5, 20.0, 80.7, 1.0e4):
        assert translate.blinn_of_beckmann(translate.beckmann_alpha(n)) == pytest.approx(n, rel=1e-12)
    a = 0.3
    g = translate.ggx_alpha(a)
    assert translate.beckmann_of_ggx(g) == pytest.approx(a, rel=1e-15)
    t2 = a * a * math.log(2.0)  # Beckmann's exp(-tan^2 / a^2) halves here ...
    assert g**4 / (g * g + t2) ** 2 == pytest.approx(0.5, rel=1e-12)  # ... and GGX's a^4 / (a^2 + tan^2)^2
    for model in reflection.widths():  # every model's width through n' and back
        width = reflection.from_blinn(model, 80.7)
        assert reflection.from_blinn(model, reflection.blinn_of(model, width)) == pytest.approx(width, rel=1e-9)
    with pytest.raises(ValueError, match="a mirror"):
        reflection.blinn_of("ggx", 0.0)
    with pytest.raises(ValueError, match="no width"):
        reflection.blinn_of("lambert", 1.0)


def test_the_residual_by_hand():
    w = np.array([1.0, 2.0, 1.0])
    a = np.array([1.0, 2.0, 0.5])
    assert fitting.residual(a, a, w) == (0.0, 1.0)
    r, s = fitting.residual(a, 4.0 * a, w)
    assert s == pytest.approx(0.25) and r == pytest.approx(0.0, abs=1e-15)
    b = np.array([0.0, 1.0, 1.0])  # s = (2 x 2 x 1 + 0.5) / (2 + 1), and what is left of a - s b
    s = 4.5 / 3.0
    want = math.sqrt((1.0 + 2.0 * (2.0 - s) ** 2 + (0.5 - s) ** 2) / (1.0 + 8.0 + 0.25))
    assert fitting.residual(a, b, w) == pytest.approx((want, s), rel=1e-12)


@pytest.mark.parametrize(
    ("source", "target"),
    [(a, b) for a, b in itertools.pairwise(LADDER)] + [(b, a) for a, b in itertools.pairwise(LADDER)],
)
def test_the_fitted_map_leaves_less_than_the_closed_form(source, target):
    samples = fitting.Samples()
    closed, fitted = fitting.closed(SOURCES[source], target, samples), fitting.fit(SOURCES[source], target, samples)
    print(
        f"\n{source} -> {target}: closed {closed.width:.4g} r {closed.residual:.4f}, fit {fitted.width:.4g} "
        f"r {fitted.residual:.4f}"
    )
    assert fitted.residual <= closed.residual
    if abs(closed.width / fitted.width - 1.0) > 1e-3:  # where the closed form misses the minimum, it leaves more
        assert fitted.residual < closed.residual
    for step in (0.999, 1.001):  # a minimum: either side of it leaves more
        near = fitting.measure(SOURCES[source], target, fitted.width * step, samples)
        assert near.residual >= fitted.residual - 1e-12


def image(lobe: Lobe) -> np.ndarray:
    """The slides' three spheres lit by their point light, specular only, k_s = the lobe's weight."""
    desc = presets.get("phong-n").scene((128, 64))
    desc.options.ambient = desc.options.diffuse = False
    desc.options.saturation = "none"
    for m in desc.materials.values():
        m.specular, m.params, m.ks = lobe.model, dict(lobe.params), 1.0
    return reference.render(Scene.from_dict(desc.to_dict()))[..., 0] * lobe.weight


@pytest.mark.parametrize(("source", "target"), [("phong", "blinn-phong"), ("beckmann", "ggx"), ("ggx", "beckmann")])
def test_the_fitted_map_leaves_less_on_a_rendered_image_too(source, target):
    """The fit saw the lobes in the x-z plane only; a render sees every light and view angle the spheres
    hold, out of that plane too."""
    want = image(SOURCES[source])
    left = {}
    for kind, match in (
        ("closed", fitting.closed(SOURCES[source], target)),
        ("fit", fitting.fit(SOURCES[source], target)),
    ):
        got = image(Lobe(target, match.params, match.scale))
        left[kind] = math.sqrt(float(np.mean((want - got) ** 2)) / float(np.mean(want**2)))
    print(f"\n{source} -> {target}: relative RMSE on the image, closed {left['closed']:.4f}, fit {left['fit']:.4f}")
    assert left["fit"] < 0.9 * left["closed"]


def test_bad_input_is_one_clear_error():
    with pytest.raises(ValueError, match="no width to fit"):
        fitting.fit(SOURCES["phong"], "lambert")
    with pytest.raises(ValueError, match="reflects nothing"):
        fitting.fit(Lobe("phong", {"n": 20.0}, 0.0), "ggx")
