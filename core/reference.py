"""The numpy reference renderer: analytic ray casting of the scene description, shaded by core.model.

Two modes, so that node arithmetic and tessellation error are measured apart:
- `render(scene)`: exact spheres, one ray through each pixel centre.
- `shade_passes(scene, passes)`: the same formulas evaluated on Blender's own Position, Normal and
  object-index passes, i.e. on exactly the points and normals the shader saw.
"""

from __future__ import annotations

import numpy as np

from . import model
from .camera import frame, primary_rays, view_vectors
from .scene import Scene


def intersect_spheres(scene: Scene, origins: np.ndarray, dirs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Nearest hit beyond the near clip plane: distance t (inf on a miss) and object index (-1 on a miss)."""
    _, _, forward = frame(scene.camera)
    near = scene.camera.clip_start / np.maximum(np.sum(dirs * forward, axis=-1), 1e-12)
    if scene.camera.type == "ORTHO":
        near = np.zeros(dirs.shape[:-1])  # ortho rays already start on the camera plane
    best_t = np.full(dirs.shape[:-1], np.inf)
    best_i = np.full(dirs.shape[:-1], -1)
    for k, ob in enumerate(scene.objects):
        oc = origins - np.asarray(ob.center, float)
        b = np.sum(oc * dirs, axis=-1)
        disc = b * b - (np.sum(oc * oc, axis=-1) - ob.radius**2)
        root = np.sqrt(np.maximum(disc, 0.0))
        t0, t1 = -b - root, -b + root
        t = np.where(t0 > near, t0, np.where(t1 > near, t1, np.inf))
        t = np.where(disc >= 0.0, t, np.inf)
        closer = t < best_t
        best_t = np.where(closer, t, best_t)
        best_i = np.where(closer, k, best_i)
    return best_t, best_i


def geometry(scene: Scene) -> dict[str, np.ndarray]:
    """What the camera sees: hit points P, normals N facing the viewer, object index (-1: background)."""
    origins, dirs = primary_rays(scene.camera)
    t, index = intersect_spheres(scene, origins, dirs)
    hit = index >= 0
    P = origins + dirs * np.where(hit, t, 0.0)[..., None]
    N = np.zeros_like(P)
    for k, ob in enumerate(scene.objects):
        mask = index == k
        N[mask] = (P[mask] - np.asarray(ob.center, float)) / ob.radius
    N = np.where(np.sum(N * dirs, axis=-1, keepdims=True) > 0.0, -N, N)  # back faces face the viewer
    return {"P": P, "N": N, "index": index}


def shade_passes(scene: Scene, P: np.ndarray, N: np.ndarray, index: np.ndarray) -> np.ndarray:
    """RGBA float32 (H, W, 4): the local model at points P with normals N; index -1 is background.

    Saturation is applied as the scene says: clamped per point, or normalised over the whole image.
    """
    rgba = np.zeros((*P.shape[:-1], 4), np.float32)
    V, Z = view_vectors(scene.camera, P)
    for k, ob in enumerate(scene.objects):
        mask = index == k
        if not mask.any():
            continue
        m = scene.materials[ob.material]
        rgb = model.shade(P[mask], N[mask], V[mask], Z[mask], m, scene.lights, scene.ambient, scene.fog, scene.options)
        rgba[mask, :3] = rgb
        rgba[mask, 3] = 1.0
    return model.normalize_image(rgba) if scene.options.saturation == "normalize" else rgba


def render(scene: Scene) -> np.ndarray:
    """The analytic reference image, RGBA float32 (H, W, 4)."""
    g = geometry(scene)
    return shade_passes(scene, g["P"], g["N"], g["index"])
