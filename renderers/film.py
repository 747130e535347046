"""The post step of a rendered film, shared by the Monte Carlo paths (Cycles, EEVEE, Mitsuba): depth fog
(S8) and saturation (S11) per pixel from a depth pass, and the noise of the mean of two independent halves
(docs/cycles.md, "Stopped by noise"). No bpy."""

from __future__ import annotations

from ..core import illumination, metrics
from ..core.scene import Scene


def post_process(rgba, depth, desc: Scene):
    """Depth fog (S8) and saturation (S11) on a rendered linear image, per pixel from its depth pass.

    The film is premultiplied (colour times the pixel's coverage alpha): both apply to the colour of what
    the pixel covers, colour / alpha, and the result is premultiplied again, so a pixel's uncovered part
    takes no fog."""
    covered = rgba[..., 3] > 0
    alpha = rgba[covered, 3:].astype(float)
    finished = illumination.fog_and_saturate(rgba[covered, :3] / alpha, depth[covered], desc.fog, desc.options)
    rgba[covered, :3] = alpha * finished
    return illumination.normalize_image(rgba) if desc.options.saturation == "normalize" else rgba


def noise_of_mean(a, b, depth, desc: Scene) -> float:
    """The RMSE of the mean of two independent renders a and b (raw, before the post step) of one expectation,
    against that expectation, post step included: E|a - b|^2 = 2 var, and the mean's is var / 2."""
    return metrics.errors(post_process(a.copy(), depth, desc), post_process(b.copy(), depth, desc))["rmse"] / 2.0
