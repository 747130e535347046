"""What the benchmark measures: the render paths, the RMSE targets, the full and the quick configurations."""

from __future__ import annotations

from dataclasses import dataclass, field

TARGETS = (0.01, 0.005)  # RMSE levels of the time-to-error study
STUDIES = ("models", "live", "command-line", "renderers")  # beyond the renderers: the reflection models' costs
# (models.py), the live edits and the command line's fixed costs (live.py), Mitsuba against Cycles (renderers.py)
PATH_ORDER = (  # every registered renderer has a plan, and so has each study (plans.PLANS; tests/test_bench.py)
    "reference",
    "nodes",
    "whitted",
    "cycles",
    "cycles-matched",
    "cycles-whitted",
    "cycles-local-shadow",
    "projected-shadow",
    "eevee",
    "mitsuba",
    "mitsuba-direct",
    *STUDIES,
)
WHITTED_DEPTH = 3  # of the numpy tracer, its converged image and cycles-whitted alike
KNOBS = ("segments", "spheres", "spp", "settings", "denoise", "depth", "engine", "graphs")  # a point's rendering knobs


@dataclass(frozen=True)
class SizePlan:
    """What is measured at one image size (square, size x size)."""

    size: int
    tte: bool  # search samples per pixel for the RMSE targets here (else the fixed `spp` points)
    spp: tuple[int, ...]  # Cycles points where not searching
    denoise_spp: tuple[int, ...]  # Cycles points with the denoiser (OIDN) on
    converged: dict[str, int]  # path -> samples of each of the two seeded halves of its converged image
    whitted_spp: tuple[int, ...]
    eevee_spp: tuple[int, ...]
    eevee_converged: int = 16  # EEVEE has no seed: its converged image is one render (also the warm-up)
    paths: tuple[str, ...] | None = None  # None: every path


@dataclass(frozen=True)
class Config:
    name: str
    runs: int
    tessellations: tuple[int, ...]  # sphere segments for the node path sweep (rings = segments / 2)
    max_spp: int  # the time-to-error search doubles spp up to here...
    max_point_seconds: float  # ...while the next point's render is predicted to take no longer than this
    memory_renders: int
    memory_size: int
    sweep_renders: int  # renders of the command-line study's sweep in one process...
    command_line_runs: int  # ...and its rounds (each starts four processes)
    plans: tuple[SizePlan, ...]
    renderer_rmse: float  # where the renderers study stops each renderer by noise (renderers.py)...
    renderer_runs: int  # ...and its rounds: a render at 0.01 takes minutes
    presets: dict[str, str] = field(
        default_factory=lambda: {"local": "rgb", "shadows": "shadows", "whitted": "whitted"}
    )


FULL = Config(
    name="full",
    runs=5,
    tessellations=(64, 128, 256, 384, 512),
    max_spp=512,
    max_point_seconds=20.0,
    memory_renders=100,
    memory_size=256,
    sweep_renders=4,
    command_line_runs=5,
    renderer_rmse=TARGETS[0],
    renderer_runs=1,
    plans=(
        SizePlan(
            256,
            tte=True,
            spp=(),
            denoise_spp=(1, 4, 16),
            converged={"cycles": 256, "cycles-matched": 128, "cycles-whitted": 128, "whitted": 64},
            whitted_spp=(1, 4, 16),
            eevee_spp=(1, 4),
            eevee_converged=16,
        ),
        SizePlan(
            512,
            tte=False,
            spp=(1, 16),
            denoise_spp=(4,),
            converged={"cycles": 64, "cycles-matched": 32, "cycles-whitted": 32, "whitted": 16},
            whitted_spp=(1, 4),
            eevee_spp=(1,),
            eevee_converged=4,
        ),
    ),
)

# CI's configuration: every path at the first size, the fixed-spp plan on a few at the second.
QUICK = Config(
    name="quick",
    runs=2,
    tessellations=(32, 64),
    max_spp=4,
    max_point_seconds=2.0,
    memory_renders=6,
    memory_size=48,
    sweep_renders=2,
    command_line_runs=1,
    renderer_rmse=0.05,  # 1 / 25 of the samples of 0.01: seconds at 64 x 64
    renderer_runs=1,
    plans=(
        SizePlan(
            64,
            tte=True,
            spp=(),
            denoise_spp=(2,),
            converged={"cycles": 8, "cycles-matched": 4, "cycles-whitted": 4, "whitted": 4},
            whitted_spp=(1, 2),
            eevee_spp=(1,),
            eevee_converged=2,
        ),
        SizePlan(
            48,
            tte=False,
            spp=(1, 2),
            denoise_spp=(),
            converged={"cycles": 4, "whitted": 2},
            whitted_spp=(1,),
            eevee_spp=(),
            paths=("reference", "nodes", "whitted", "cycles"),
        ),
    ),
)
