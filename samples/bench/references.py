"""The images the points are measured against, each made once per run: the numpy local model of a preset
(with or without S16's shadow rays) and converged renders, the mean of two seeded halves with the noise
that mean still has. Every converged image also gets its row in the report's converged table here."""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from illumination_lab.core import metrics, reference, whitted
from illumination_lab.renderers.result import Result

from .config import WHITTED_DEPTH
from .scenes import scene


@dataclass
class Converged:
    """A path's converged image: the mean of two renders with seeds 1 and 2 (the points use seed 0), and
    the RMSE of that mean against its own expectation, rmse(a, b) / 2 (independent halves)."""

    rgba: np.ndarray
    noise: float | None
    spp: int
    halves: int
    seconds: float


def converge(run: Callable[[int], Result], spp: int, halves: int = 2) -> Converged:
    """The mean of `halves` renders of run(seed) (seeds 1, 2, ...) and the noise estimate of that mean. A half
    rendered on a cluster (cluster.py) brings its render time as seconds["remote"]."""
    start = time.perf_counter()
    results = [run(seed) for seed in range(1, halves + 1)]
    images = [r.rgba for r in results]
    mean = np.mean(images, axis=0)
    noise = metrics.errors(images[0], images[1])["rmse"] / 2.0 if halves == 2 else None
    seconds = time.perf_counter() - start + sum(r.seconds.get("remote", 0.0) for r in results)
    return Converged(mean.astype(np.float32), noise, spp, halves, seconds)


def less_noise(rmse: float, noise: float | None) -> float:
    """`rmse` against a converged image with that image's own noise removed (in quadrature)."""
    return math.sqrt(max(rmse**2 - (noise or 0.0) ** 2, 0.0))


@dataclass
class References:
    """The reference images of one run, each made on first use; a store of them that outlives the run
    (a cache) would go here."""

    converged: list[dict] = field(default_factory=list)  # the report's converged table, a row per image
    # converged halves rendered on a cluster (cluster.prefetch): (path, settings, size, spp, seed) -> Result
    prefetched: dict = field(default_factory=dict)
    _local: dict = field(default_factory=dict)
    _whitted: dict = field(default_factory=dict)

    def local(self, preset: str, size: int, shadows: bool):
        """The local model (numpy reference, optionally with S16's shadow rays) and its object index."""
        key = (preset, size, shadows)
        if key not in self._local:
            desc = scene(preset, size)
            self._local[key] = (reference.render(desc, shadows=shadows), reference.geometry(desc)["index"])
        return self._local[key]

    def whitted(self, preset: str, size: int, spp: int) -> Converged:
        """S18's numpy tracer at WHITTED_DEPTH, converged from two stratified halves of `spp` samples."""
        if size not in self._whitted:
            desc = scene(preset, size)

            def run(seed):
                return self.half("whitted", "stratified", size, spp, seed) or Result(
                    whitted.render(desc, WHITTED_DEPTH, spp, "stratified", seed)[0], desc, {}
                )

            self._whitted[size] = self.add("whitted", "stratified", size, converge(run, spp))
        return self._whitted[size]

    def half(self, path: str, settings: str, size: int, spp: int, seed: int) -> Result | None:
        """A converged half rendered on a cluster, or None: render it here."""
        return self.prefetched.get((path, settings, size, spp, seed))

    def add(self, path: str, settings: str, size: int, conv: Converged) -> Converged:
        """Record `conv` in the converged table."""
        self.converged.append(
            {
                "path": path,
                "settings": settings,
                "size": f"{size}x{size}",
                "spp": conv.spp,
                "halves": conv.halves,
                "noise_rmse": conv.noise,
                "seconds": conv.seconds,
            }
        )
        return conv
