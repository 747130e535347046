"""The benchmark behind samples/bench_render.py (issue 9; method and results in docs/bench.md), a module
per concern:

- config: the render paths, the RMSE targets, the full and quick configurations;
- scenes: the scene descriptions the plans render;
- study: one run's collected points, and how a point is recorded;
- references: the images the points are measured against (the numpy local model, converged renders);
- timing, profiling: medians of interleaved runs; where Cycles' render time goes;
- plans, cycles_plans: a plan per render path (cycles_plans: the three Cycles paths);
- time_to_error: the samples and time each Cycles path needs to reach the targets;
- renderers: Mitsuba against Cycles, each stopped by noise at RMSE 0.01 (issue 25);
- memory: the memory sweep, in a fresh process;
- live: the live edits' latency and the command line's fixed costs (issue 24);
- report, markdown, plot: bench.json and points.csv, bench.md, error_vs_time.png;
- cli: the arguments and the run.

bpy and the add-on's Blender modules (renderers.cycles) are imported inside the functions that need them, so
that the arguments, --replot and the tests work without Blender.
"""

import lab

lab.load()  # the add-on as `illumination_lab`, before any module here imports from it
