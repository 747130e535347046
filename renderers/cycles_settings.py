"""Cycles render settings as a function of the scene description (no bpy).

They are derived from what the scene contains (`derived_settings`); each rule says why it
loses nothing, or what it may cost:
- bounces per kind capped at the requested depth, and 0 for a kind no material can scatter (diffuse
  needs k_d > 0, glossy needs k_s > 0 or k_r > 0, transmission needs k_t > 0): a path that would need
  such a bounce carries zero throughput, so cutting it is exact;
- volume and transparent bounces 0: no material has a volume or transparency;
- caustics (a glossy or refractive bounce after a diffuse one) wherever a diffuse surface and a glossy
  (or glass) one both exist, and no glossy blur or sample clamp (Cycles' defaults 1.0 and 10 bias
  exactly those paths): measured on the shadows preset, caustics off darkened it by RMSE 1.1e-2;
- the light tree only with 8 or more lights: with few lights plain power sampling is as good and the
  tree costs build time; no light threshold (Cycles' default 0.01 randomly drops dim light samples,
  which is noise the slides' point lights never need);
- denoising off, so images are unbiased and comparable by value; seeded;
- a fixed sample count here (adaptive sampling off); `adaptive` turns a render into one half of a cell
  stopped by noise (renderers/cycles.py `until_noise`, docs/cycles.md "Stopped by noise");
- persistent data on, so renders of a sweep reuse the BVH and the compiled shaders.

Every dict here sets the same keys: a render scene is reused, so a setting one render leaves behind
must be set again by the next.
"""

from __future__ import annotations

from ..core import reflection
from ..core.reflection import TERMS
from ..core.scene import Scene

FIXED = {  # one seeded render of exactly `samples`, neither denoised nor guided (Blender's values of the rest)
    "use_denoising": False,
    "use_adaptive_sampling": False,
    "adaptive_threshold": 0.01,
    "adaptive_min_samples": 0,
    "use_guiding": False,
    "seed": 0,
}

# A cell stopped by noise (docs/cycles.md, "Stopped by noise"): halves of adaptive samples, in rounds.
TARGET_RMSE = 0.02  # what a Cycles cell reaches by default: RMSE against its own converged image
PILOT_SAMPLES = 4  # per half, fixed, in round 0: a matte scene reaches the target there, at a quarter the cost
# The pilot stops a cell only at this share of the target: 4-sample halves miss the rare paths that carry part
# of the variance (the deck's pilot-only cells measured 1.03x to 1.27x their estimate against converged images).
PILOT_MARGIN = 0.8
MIN_SAMPLES = 4  # Cycles checks convergence every 16 samples from this on: an adaptive half takes at least 16
MAX_SAMPLES = 1024  # per pixel, half and round
ROUNDS = 5  # the pilot and 4 adaptive rounds: a cell that has not reached its target by then says so
RMSE_EXPONENT = 0.6  # a half's RMSE grows about as its adaptive threshold^0.6 (the deck's presets, 0.01 to 0.08)
FIRST_THRESHOLD = 0.025  # for a target of 0.01: the deck's median noisy preset reaches about 0.9 of it in a round
# A round at the threshold first_ceiling(0.02) = 0.079 reached 0.36 to 0.59 of the pilot's RMSE on the deck's
# presets (512 x 256). Assuming 0.5, one round lands the deck's noisy rows at 0.7 to 1.0 of the target;
# assuming the most (0.6) overshot them to 0.6 to 0.9 at up to 1.6x the samples.
PILOT_RATIO = 0.5
FIRST_GOAL = 0.85  # of the target: where the first round, merged with the pilot, should land


def first_ceiling(target: float) -> float:
    """The highest first threshold for RMSE `target`, along RMSE_EXPONENT from the calibrated one: above it a
    half sits at Cycles' 16-sample floor, where a round costs as much as a fixed one and gains less."""
    return FIRST_THRESHOLD * (target / 0.01) ** (1.0 / RMSE_EXPONENT)


def first_threshold(target: float, pilot_rmse: float) -> float:
    """The first adaptive round's threshold, from the pilot's RMSE: the round alone must reach e with
    1/e^2 = 1/(FIRST_GOAL t)^2 - 1/pilot^2, and a round at threshold x reaches about
    PILOT_RATIO pilot (x / first_ceiling(0.02))^RMSE_EXPONENT. One round at a lower threshold reaches the
    target sooner than rounds at the floor (measured: RMSE^2 x time 1.3 to 1.9x lower at 0.079 than at 16
    fixed samples, and lower again at 0.04), so the first round aims to be the last. It stays within half
    the ceiling: below, that model is unmeasured, and a scene whose noise adapts little (`whitted`'s glass,
    each path one of three closures) overshot to 0.027 for 0.04 at 146 samples a pixel."""
    ceiling = first_ceiling(target)
    need = 1.0 / (FIRST_GOAL * target) ** 2 - 1.0 / pilot_rmse**2
    if need <= 0.0:
        return ceiling
    aim = 1.0 / need**0.5 / (PILOT_RATIO * pilot_rmse)
    return min(max(first_ceiling(0.02) * aim ** (1.0 / RMSE_EXPONENT), ceiling / 2.0), ceiling)


def adaptive(settings: dict, threshold: float, seed: int) -> dict:
    """`settings` as one half of one round of a cell stopped by noise: Cycles' adaptive sampling at
    `threshold`, from MIN_SAMPLES to MAX_SAMPLES per pixel, with its own seed."""
    return {
        **settings,
        "samples": MAX_SAMPLES,
        "use_adaptive_sampling": True,
        "adaptive_threshold": threshold,
        "adaptive_min_samples": MIN_SAMPLES,
        "seed": seed,
    }


def fixed(settings: dict, samples: int, seed: int) -> dict:
    """`settings` as one half of a fixed round of a cell stopped by noise: exactly `samples`, not adaptive."""
    return {**settings, "samples": samples, "use_adaptive_sampling": False, "seed": seed}


def next_threshold(threshold: float, round_rmse: float, merged_rmse: float, target: float) -> float:
    """The threshold of the next round, so that merged with the rounds so far (by inverse variance) it
    lands at 0.9 of the target: that round alone must reach e with 1/e^2 = 1/(0.9 t)^2 - 1/merged^2."""
    goal = 0.9 * target
    alone = 1.0 / (1.0 / goal**2 - 1.0 / merged_rmse**2) ** 0.5
    return max(min(threshold * (alone / round_rmse) ** (1.0 / RMSE_EXPONENT), threshold), threshold / 16.0, 1e-4)


def scattering(desc: Scene) -> set[str]:
    """The bounce kinds the scene's local terms scatter into: each lit term's counterpart BSDF's."""
    o, kinds = desc.options, set()
    for m in desc.materials.values():
        for term, k in zip(TERMS, (m.kd, m.ks), strict=True):
            if getattr(o, term) and k > 0:
                kinds.update(reflection.MODELS[getattr(m, term)].counterpart.scatters)
    return kinds


def derived_settings(desc: Scene, depth: int, spp: int) -> dict:
    """Cycles settings that render `desc` with nothing it cannot use (see the module docstring)."""
    mats = desc.materials.values()
    kinds = scattering(desc)
    diffuse = "diffuse" in kinds
    glossy = "glossy" in kinds or any(m.kr > 0 for m in mats)
    transmission = any(m.kt > 0 for m in mats)
    return {
        "samples": spp,
        "max_bounces": depth,
        "diffuse_bounces": depth if diffuse else 0,
        "glossy_bounces": depth if glossy else 0,
        "transmission_bounces": depth if transmission else 0,
        "volume_bounces": 0,
        "transparent_max_bounces": 0,
        "caustics_reflective": diffuse and glossy,
        "caustics_refractive": diffuse and transmission,
        "blur_glossy": 0.0,
        "sample_clamp_direct": 0.0,
        "sample_clamp_indirect": 0.0,
        "use_light_tree": len(desc.lights) >= 8,
        "light_sampling_threshold": 0.0,
        **FIXED,
    }


def cycles_defaults(spp: int) -> dict:
    """What a new scene has (Blender 5.0), at `spp` samples and with the denoiser off, so that the
    comparison with derived settings is one of unbiased estimates."""
    return {
        "samples": spp,
        "max_bounces": 12,
        "diffuse_bounces": 4,
        "glossy_bounces": 4,
        "transmission_bounces": 12,
        "volume_bounces": 0,
        "transparent_max_bounces": 8,
        "caustics_reflective": True,
        "caustics_refractive": True,
        "blur_glossy": 1.0,
        "sample_clamp_direct": 0.0,
        "sample_clamp_indirect": 10.0,
        "use_light_tree": True,
        "light_sampling_threshold": 0.01,
        **FIXED,
    }


WHITTED_CYCLES = {  # what makes a Cycles path S18's, on top of any other settings
    "diffuse_bounces": 0,  # S18 follows no diffuse inter-reflection
    "caustics_reflective": False,  # a shadow ray goes straight to the light, never by a mirror or glass
    "caustics_refractive": False,
}
