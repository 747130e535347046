"""Where Blender's render time goes, read from the progress messages Cycles posts as it works."""

from __future__ import annotations

import time


class Profiler:
    """Where Blender's render time goes, from the render_stats messages Cycles posts as it works: each
    message's time until the next is charged to its phase; the last (Finished) runs to render_post,
    i.e. the EXR write. A phase list per render, read by `phases()`."""

    PHASES = (
        ("Synchronizing", "sync"),
        ("Updating Shaders", "shaders"),
        ("Loading render kernels", "kernels"),
        ("Updating Scene BVH", "bvh"),
        ("Updating", "scene update"),
        ("Sample", "sampling"),
        ("Rendered", "sampling"),
        ("Denoising", "denoise"),
        ("Finished", "exr write"),
        ("Time:", "exr write"),
    )
    STATUS = ("Fra:", "Mem:", "Remaining:", "Time:", "Peak:")

    def __init__(self, bpy):
        self.log: list[tuple[float, str]] = []
        self.layers: set[str] = set()  # "<scene>, <view layer>": a status field of Blender 4.x's messages
        bpy.app.handlers.render_stats.append(self._stats)
        bpy.app.handlers.render_pre.append(self._pre)
        bpy.app.handlers.render_post.append(self._mark("post"))

    def _stats(self, stats, *_):
        # "Remaining: 00:00.10 | Mem: 18M | Sample 1/8" (4.2: "Fra:1 Mem:18M (Peak 18M) | Time:00:00.10 |
        # Mem:0.4M, Peak:0.4M | Scene, ViewLayer | Sample 1/8"): the message is what follows the status fields.
        fields = stats.split(" | ")
        while len(fields) > 1 and (fields[0].startswith(self.STATUS) or fields[0] in self.layers):
            fields.pop(0)
        self.log.append((time.perf_counter(), " | ".join(fields)))

    def _pre(self, scene, *_):
        self.layers = {f"{scene.name}, {layer.name}" for layer in scene.view_layers}
        self._mark("pre")()

    def _mark(self, what):
        def handler(*_):
            self.log.append((time.perf_counter(), f"<{what}>"))

        return handler

    def start(self) -> None:
        self.log.clear()

    def phases(self) -> dict[str, float]:
        out: dict[str, float] = {}
        for (t0, text), (t1, _) in zip(self.log, self.log[1:], strict=False):
            name = next((n for prefix, n in self.PHASES if text.startswith(prefix)), "other")
            if text == "<pre>":
                name = "pre-sync"
            out[name] = out.get(name, 0.0) + t1 - t0
        return out
