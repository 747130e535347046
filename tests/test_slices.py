"""BRDF slices (core/slices.py): Rusinkiewicz's (theta_h, theta_d, phi_d) and back to float64 rounding, the
image slice's directions in closed form, Lambert's slice albedo / pi, the Phong family's ridge at
theta_h = 0, reciprocity as each model declares it, the pictures' masks and scales, the models sheet's row
of slices and `samples/models.py slices`. No bpy."""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import OpenImageIO as oiio
import pytest

from illumination_lab.core import slices
from illumination_lab.core.lobes import Lobe
from illumination_lab.core.reflection import MODELS
from illumination_lab.sheets import plans

ROOT = Path(__file__).resolve().parents[1]
EPS = 2.0**-53
ROUND_TRIP = 64 * EPS  # over |L + V|: docs/conventions.md, "BRDF slices"


def defaults(model: str, weight: float = 1.0) -> Lobe:
    return Lobe(model, {p.key: p.default for p in MODELS[model].params}, weight)


def hemisphere(rng, count):
    v = rng.normal(size=(count, 3))
    v[:, 2] = np.abs(v[:, 2])
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def test_the_angles_round_trip_to_float64_rounding():
    """L, V -> (theta_h, theta_d, phi_d, phi_h) -> L, V within 64 ulp of 1 over |L + V| (docs/conventions.md),
    over random pairs and the near-degenerate ones: L = V (theta_d = 0) and L, V near opposite at the horizon
    (|L + V| = 2e-7), where the half vector's rounding grows as 1 / |L + V|."""
    rng = np.random.default_rng(23)
    L, V = hemisphere(rng, 20000), hemisphere(rng, 20000)
    grazing = np.array([math.cos(1e-6), 0.0, 1e-6])
    L = np.concatenate([L, L[:50], [grazing]])
    V = np.concatenate([V, L[:50], [grazing * np.array([-1.0, 1.0, 1.0]) + [0.0, 1e-7, 0.0]]])
    V /= np.linalg.norm(V, axis=1, keepdims=True)
    theta_h, theta_d, phi_d, phi_h = slices.angles(L, V)
    back_L, back_V = slices.directions(theta_h, theta_d, phi_d, phi_h)
    bound = ROUND_TRIP / np.linalg.norm(L + V, axis=-1, keepdims=True)
    assert (np.abs(back_L - L) <= bound).all() and (np.abs(back_V - V) <= bound).all()
    assert np.abs(theta_d[20000:20050]).max() <= ROUND_TRIP  # L = V: no difference angle
    with pytest.raises(ValueError, match="no half vector"):
        slices.angles(L[:1], -L[:1])


def test_the_image_slice_is_the_closed_form_and_phi_d_plus_pi_swaps_l_and_v():
    """At phi_d = 90 degrees, L = (cos td sin th, sin td, cos td cos th), V the same with -sin td (the module's
    derivation): N.L = N.V > 0 at every pixel, nothing masked; at any phi_d, phi_d + pi gives V, L."""
    th, td = slices.grid(30)
    L, V = slices.directions(th, td, slices.PHI_D)
    want = np.stack([np.cos(td) * np.sin(th), np.sin(td), np.cos(td) * np.cos(th)], axis=-1)
    np.testing.assert_allclose(L, want, rtol=0, atol=4 * EPS)
    np.testing.assert_allclose(V, want * [1.0, -1.0, 1.0], rtol=0, atol=4 * EPS)
    assert np.isfinite(slices.image_slice(defaults("ggx"), 30).values).all()
    for phi_d in (0.3, 1.2, 2.5):
        L, V = slices.directions(th, td, phi_d)
        swapped_L, swapped_V = slices.directions(th, td, phi_d + math.pi)
        np.testing.assert_allclose(swapped_L, V, rtol=0, atol=4 * EPS)
        np.testing.assert_allclose(swapped_V, L, rtol=0, atol=4 * EPS)


def test_lamberts_slice_is_its_albedo_over_pi_where_both_are_above_the_horizon():
    """f = k_d / pi exactly but for rounding: k_d (N.L), over N.L, over pi, three roundings against the one
    of k_d / pi, within 2 ulp; masked exactly where the closed form puts L or V below the horizon:
    L_z, V_z = cos td cos th -/+ sin td cos pd sin th."""
    for phi_d in (slices.PHI_D, math.radians(40.0), math.radians(140.0)):  # at 40, L goes below; at 140, V
        s = slices.image_slice(defaults("lambert", 0.8), 40, phi_d)
        th, td = slices.grid(40)
        tilt = np.sin(td) * math.cos(phi_d) * np.sin(th)
        below = (np.cos(td) * np.cos(th) - tilt <= 0) | (np.cos(td) * np.cos(th) + tilt <= 0)
        np.testing.assert_array_equal(np.isnan(s.values), below)
        assert below.any() == (phi_d != slices.PHI_D)
        np.testing.assert_allclose(s.values[~below], 0.8 / math.pi, rtol=2 * EPS, atol=0)


def test_the_phong_family_peaks_at_theta_h_0():
    """Blinn-Phong's f = cos^(n-1) th / (pi cos td) falls from theta_h = 0 in every row (n > 1). Phong's
    f = (1 - 2 cos^2 td sin^2 th)_+^n / (pi cos td cos th) (R.V on the slice) falls from theta_h = 0 in each
    row theta_d < 45 degrees and, past 45, rises to the grazing edge (1 - 2 cos^2 td > 0 over cos th -> 0)."""
    blinn = slices.image_slice(defaults("blinn-phong"), 60).values
    assert (np.diff(blinn, axis=1) < 0).all()
    phong = slices.image_slice(defaults("phong"), 60).values
    _, td = slices.grid(60)
    below = td[:, 0] < math.radians(45.0)
    assert (np.argmax(phong[below], axis=1) == 0).all()
    assert (np.diff(phong[below], axis=1) <= 0).all()
    assert (phong[~below, -1] > phong[~below, -2]).all()


@pytest.mark.parametrize("name", list(MODELS))
def test_a_slice_is_reciprocal_as_the_model_declares_it(name):
    """f(L, V) = f(V, L) over the slice at phi_d = 45 degrees, to the harness's 1e-10 (docs/conventions.md,
    Reciprocity), for a model that declares it; one that does not differs by more there."""
    lobe = defaults(name)
    th, td = slices.grid(45)
    L, V = slices.directions(th, td, math.radians(45.0))
    forward, backward = slices.brdf(lobe, L, V), slices.brdf(lobe, V, L)
    peak = np.nanmax(np.abs(forward))
    same = np.allclose(forward, backward, rtol=1e-10, atol=1e-10 * peak, equal_nan=True)
    assert same == MODELS[name].reciprocal


def test_the_pictures_mask_and_scales():
    """A masked pixel is the grey checker and no other is; a picture draws the slice's pixels (nearest, where
    smaller) on the whole slice's scale; the log map is 1 at the peak and 0 six decades below; a model minus
    itself is the diverging map's white; a difference refuses another phi_d."""
    s = slices.image_slice(defaults("ggx"), 32, math.radians(40.0))
    rgb = slices.colours(s, False)
    grey = np.isin(rgb[..., 0], slices.MASKED) & (rgb.max(-1) == rgb.min(-1))
    np.testing.assert_array_equal(grey, np.isnan(s.values[::-1]))
    np.testing.assert_array_equal(slices.picture(s, (40, 32))[:, :32], rgb)  # 32 pixels a side: as they are
    fine = slices.image_slice(defaults("ggx"), 64)  # at 32 a side, every second pixel, on the whole slice's scale
    every_second = slices.Slice("", fine.values[1::2, 1::2], fine.phi_d)
    want = slices.colours(every_second, False, slices.scale_of(fine))
    np.testing.assert_array_equal(slices.picture(fine, (40, 32))[:, :32], want)
    top = slices.scale_of(s)
    np.testing.assert_allclose(slices.log_level(np.array([top, top * 1e-3, top * 1e-6]), top), [1.0, 0.5, 0.0])
    np.testing.assert_allclose(slices.signed_level(np.array([-top, 0.0, top]), top), [-1.0, 0.0, 1.0])
    same = slices.difference(s, s)
    assert not np.nanmax(np.abs(same.values))
    white = slices.colours(same, True)[~np.isnan(same.values[::-1])]
    np.testing.assert_allclose(white, np.broadcast_to(slices.SIGNED[2], white.shape))
    with pytest.raises(ValueError, match="differ in size or phi_d"):
        slices.difference(s, slices.image_slice(defaults("ggx"), 32))


def test_the_models_sheet_shows_a_slice_per_model_and_per_pair(tmp_path):
    """The sheet's slice row: each column's own lobe, then each pair's difference, drawn where the record
    says, as the plan's cells draw them."""
    plan = plans.model_sheet("model-ladder", (160, 64), [plans.Column("reference")])
    n = plan.width
    assert [s.lobe for s in plan.slices[:n]] == [p.lobes[0] for p in plan.pictures[:n]]
    assert [(s.lobe, s.minus) for s in plan.slices[n:]] == [p.lobes for p in plan.pictures[n:]]
    script = ROOT / "samples" / "sheets.py"
    args = ["models", "--renderers", "reference", "--size", "160", "64", "--out", tmp_path, "--jobs", "1"]
    done = subprocess.run([sys.executable, script, *map(str, args)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    record = json.loads((tmp_path / "models-model-ladder.json").read_text())
    sheet = oiio.ImageBuf(str(tmp_path / "models-model-ladder.png")).get_pixels(oiio.FLOAT)
    assert [s["title"] for s in record["slices"]] == [s.title for s in plan.slices]
    for drawn, cut in zip(record["slices"], plan.slices, strict=True):
        x, y, w, h = drawn["box"]
        np.testing.assert_allclose(sheet[y : y + h, x : x + w], cut.cell((160, 64)).picture, atol=0.5 / 255 + 1e-6)


def test_the_command_line_writes_the_slices_and_their_numbers(tmp_path):
    out = tmp_path / "slices.png"
    script = ROOT / "samples" / "models.py"
    done = subprocess.run(
        [sys.executable, script, "slices", "--models", "phong,ggx", "--size", "24", "--out", out],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr
    record = json.loads(out.with_suffix(".json").read_text())
    for entry in record["models"]:
        want = slices.image_slice(Lobe(entry["model"], entry["params"]), 24)
        assert (entry["peak"], entry["at_theta_h"], entry["at_theta_d"]) == pytest.approx(want.peak)
    assert len(record["differences"]) == 1 and oiio.ImageInput.open(str(out)) is not None
    bad = subprocess.run(
        [sys.executable, script, "slices", "--models", "phong,nope", "--out", tmp_path / "bad.png"],
        capture_output=True,
        text=True,
    )
    assert bad.returncode == 2 and "unknown reflection models ['nope']" in bad.stderr
    assert len(bad.stderr.strip().splitlines()) == 1 and not list(tmp_path.glob("bad*"))
