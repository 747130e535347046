"""Cycles settings against each other on one preset (docs/bench.md, "Issue 15"): path guiding, the
light-sampling choice, Cycles' defaults and the shipped cell stopped by noise, beside the derived settings.

    python samples/cycles_variants.py [--preset shadows] [--size 256] [--spp 64] [--reference-spp 1024]

Each variant renders twice (seeds 3 and 4): its noise is rmse(a, b) / sqrt 2, its time to RMSE 0.01 follows
1 / sqrt(spp), and its bias is the mean over covered pixels of their mean against the converged image (2 x
--reference-spp derived samples, seeds 101 and 102), in standard errors. Prints one line per variant.
"""

import argparse
import atexit
import math
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import lab

PACKAGE = lab.load()
from illumination_lab.core import metrics, presets  # noqa: E402
from illumination_lab.renderers import cycles  # noqa: E402
from illumination_lab.renderers.cycles_settings import cycles_defaults, derived_settings  # noqa: E402

GUIDING = {"use_guiding": True, "use_surface_guiding": True, "guiding_training_samples": 128}


def variants(desc, spp: int) -> dict[str, dict]:
    derived = derived_settings(desc, 4, spp)
    return {
        "derived (MIS)": derived,
        "next-event estimation only": {**derived, "direct_light_sampling_type": "NEXT_EVENT_ESTIMATION"},
        "forward path tracing only": {**derived, "direct_light_sampling_type": "FORWARD_PATH_TRACING"},
        "path guiding": {**derived, **GUIDING},
        "path guiding p 0.8, 32 training": {
            **derived,
            **GUIDING,
            "surface_guiding_probability": 0.8,
            "guiding_training_samples": 32,
        },
        "Cycles' defaults, depth 4": {**cycles_defaults(spp), "max_bounces": 4},
    }


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--preset", default="shadows")
    parser.add_argument("--size", type=int, default=256)
    parser.add_argument("--spp", type=int, default=64)
    parser.add_argument("--reference-spp", type=int, default=1024)
    args = parser.parse_args(argv)
    PACKAGE.register()
    atexit.register(PACKAGE.unregister)
    desc = presets.get(args.preset).scene((args.size, args.size))

    def render(settings, seed):
        return cycles.render_cycles(desc, depth=4, settings={**settings, "seed": seed}).rgba

    converged = derived_settings(desc, 4, args.reference_spp)
    ra, rb = render(converged, 101), render(converged, 102)
    ref, ref_noise = (ra + rb) / 2.0, metrics.errors(ra, rb)["rmse"] / 2.0
    covered = ref[..., 3] > 0
    print(f"{args.preset} {args.size}x{args.size}: converged image's own noise {ref_noise:.1e}", flush=True)
    for name, settings in variants(desc, args.spp).items():
        start = time.perf_counter()
        a, b = render(settings, 3), render(settings, 4)
        seconds = (time.perf_counter() - start) / 2.0
        noise = metrics.errors(a, b)["rmse"] / math.sqrt(2.0)
        bias = float(((a + b) / 2.0 - ref)[..., :3].mean(-1)[covered].mean())
        se = math.hypot(noise / math.sqrt(2.0), ref_noise) / math.sqrt(covered.sum())
        to = seconds * (noise / 0.01) ** 2
        print(
            f"{name:32s} {args.spp} spp: noise {noise:.2e}, {seconds:.2f} s, to 0.01 ~{to:.2f} s, "
            f"bias {bias:+.1e} ({bias / se:+.1f} SE)",
            flush=True,
        )
    start = time.perf_counter()
    cell = cycles.path_traced(desc, rmse=0.01)
    seconds, s = time.perf_counter() - start, cell.settings["sampling"]
    true = math.sqrt(max(metrics.errors(cell.rgba, ref)["rmse"] ** 2 - ref_noise**2, 0.0))
    print(
        f"{'stopped by noise at 0.01':32s} {seconds:.2f} s, {s['samples_mean']:.0f} spp, {len(s['rounds'])} rounds: "
        f"said {s['rmse_estimate']:.4f}, against the converged image {true:.4f}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main(lab.arguments()))
