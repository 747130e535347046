"""The samples and time each Cycles path needs to reach the RMSE targets, read from its search series."""

from __future__ import annotations

import itertools
import math

from .config import TARGETS
from .cycles_plans import CYCLES_PATHS


def crossing(series: list[dict], target: float, key: str = "rmse", extrapolate: bool = True) -> dict:
    """Time and spp where the error first falls to `target`, interpolated in log-log between the two
    points around it. Where the search stopped above it (its budget spent), the error's line through
    the last two points in log-log gives the spp, and the time follows the same two points' affine fit
    in spp (render time is a fixed cost plus a cost per sample), flagged `extrapolated`."""
    pts = sorted(series, key=lambda p: p["spp"])

    def along(p0, p1):
        f = (math.log(target) - math.log(p0[key])) / (math.log(p1[key]) - math.log(p0[key]))

        def at(a, b):
            return math.exp(math.log(a) + f * (math.log(b) - math.log(a)))

        return {"seconds": at(p0["wall_s"], p1["wall_s"]), "spp": at(p0["spp"], p1["spp"])}

    for p0, p1 in itertools.pairwise(pts):
        if p0[key] > target >= p1[key]:
            bracket = [p0["spp"], p1["spp"]]
            if p1[key] <= 0.0:
                return {"reached": True, "seconds": p1["wall_s"], "spp": p1["spp"], "bracket": bracket}
            return {"reached": True, "extrapolated": False, "bracket": bracket, **along(p0, p1)}
    if pts and pts[0][key] <= target:  # already there at the fewest samples: at most that time
        return {"reached": True, "extrapolated": False, "seconds": pts[0]["wall_s"], "spp": pts[0]["spp"],
                "bracket": [pts[0]["spp"]] * 2}  # fmt: skip
    last = [pts[-1]["spp"]] if pts else []
    if extrapolate and len(pts) >= 2 and 0.0 < pts[-1][key] < pts[-2][key]:
        p0, p1 = pts[-2], pts[-1]
        spp = along(p0, p1)["spp"]
        per_spp = (p1["wall_s"] - p0["wall_s"]) / (p1["spp"] - p0["spp"])  # render time is affine in spp
        seconds = p1["wall_s"] + max(per_spp, 0.0) * (spp - p1["spp"])
        return {"reached": False, "extrapolated": True, "bracket": last, "seconds": seconds, "spp": spp}
    return {"reached": False, "extrapolated": False, "seconds": None, "spp": None, "bracket": last}


def rows(points: list[dict]) -> list[dict]:
    """Per Cycles path, size and target: its search series against its own converged image, and the
    renderer as it ships stopped by noise at the target (cycles_plans.Series.stopped_by_noise)."""
    noise = {(p["path"], p["size"], p["rmse_target"]): p for p in points if p.get("settings") == "stopped by noise"}
    out = []
    for name in CYCLES_PATHS:
        searched = [p for p in points if p["path"] == name and p.get("tte_series")]
        for size in sorted({p["size"] for p in searched}):
            series = [p for p in searched if p["size"] == size]
            for target in TARGETS:
                stopped = noise.get((name, size, target))
                keep = ("wall_s", "rmse", "rmse_estimate", "spp", "rounds", "bias", "bias_se")
                out.append(
                    {
                        "path": name,
                        "preset": series[0]["preset"],
                        "size": size,
                        "target_rmse": target,
                        "derived": crossing(series, target),
                        # the renderer as it ships, stopped by noise at this target
                        "stopped_by_noise": None if stopped is None else {k: stopped[k] for k in keep},
                    }
                )
    return out
