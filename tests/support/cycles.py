"""Cycles' renders beside the local model: the reference averaged over each pixel as Cycles samples it,
the pixels away from silhouettes, a one-sample render of an exact counterpart against the numpy
reference on its own passes (inside bounds.cycles_bound where Cycles' bump map correction is not at
work), and Cycles' Metallic BSDF put in place of a Glossy one."""

import math

import numpy as np

from illumination_lab.core import bounds, metrics, reference
from illumination_lab.core.camera import frame
from illumination_lab.core.scene import Scene


def supersampled_reference(desc, n: int = 8) -> np.ndarray:
    """The local model averaged over each pixel (an n x n grid of sub-pixel samples), as Cycles averages
    its samples over the pixel: render n times larger and average n x n blocks (premultiplied alpha)."""
    w, h = desc.camera.resolution
    big = type(desc)(
        **{**desc.__dict__, "camera": type(desc.camera)(**{**desc.camera.__dict__, "resolution": (w * n, h * n)})}
    )
    img = reference.render(big)
    img[..., :3] *= img[..., 3:]
    return img.reshape(h, n, w, n, 4).mean(axis=(1, 3))


def away_from_silhouettes(result, desc):
    """The pixels where the render and the analytic reference show the same object, 2 in from its edges."""
    return metrics.away_from_edges(result.passes["index"], reference.geometry(desc)["index"], band=2)


def bump_correction_free(desc: Scene, P: np.ndarray, N: np.ndarray, index: np.ndarray) -> np.ndarray:
    """The pixels where Cycles' bump map correction (on by default; ensure_valid_specular_reflection in
    kernel/closure/bsdf_util.h) leaves a glossy closure's normal as the Normal pass has it.

    Cycles raises N towards the triangle's normal Ng where the mirror direction R = 2 (N.V) N - V has
    Ng.R < min(0.9 Ng.V, 0.01). With delta the angle between N and Ng, Ng.V <= N.V + delta and
    N.Ng = cos delta, so Ng.R >= N.V (2 cos delta - 1) - delta, which is at least 0.01 wherever
    N.V >= (0.01 + delta) / (2 cos delta - 1). A sphere's interpolated normal lies within one step of its
    latitude-longitude grid of its triangle's normal: delta <= max(2 pi / segments, pi / rings)."""
    eye = frame(desc.camera)[0]
    V = eye - P
    V /= np.maximum(np.linalg.norm(V, axis=-1, keepdims=True), 1e-300)
    NV = np.sum(N * V, axis=-1)
    free = np.zeros(index.shape, bool)
    for k, ob in enumerate(desc.objects):
        delta = max(2.0 * math.pi / ob.segments, math.pi / ob.rings)
        free |= (index == k) & ((0.01 + delta) / (2.0 * math.cos(delta) - 1.0) <= NV)
    return free


def assert_exact_in_cycles(desc: Scene, passes: dict, rgba: np.ndarray) -> dict:
    """Every covered pixel of a one-sample `cycles-matched` render (where the bump map correction is not at
    work) lies in bounds.cycles_bound of the numpy reference on the render's own passes; returns what was
    measured: pixels, the largest error (absolute, and relative where the value exceeds 1e-3), the
    largest share of the bound (bounds.share) where the value exceeds 1e-6, and the brightest value.
    (Below that, where the lobe's exp underflows, Cycles may flush to 0 a value of 1e-37 whose interval
    is a few float32 minimums wide: inside the bound, at a large share of a meaningless room.)"""
    P, N, index = passes["Position"].astype(float), passes["Normal"].astype(float), passes["index"]
    bound = bounds.cycles_bound(desc, P, N, index)
    ref = reference.shade_passes(desc, P, N, index)[..., :3].astype(float)
    mask = (rgba[..., 3] > 0) & bump_correction_free(desc, P, N, index)
    rgb = rgba[..., :3].astype(float)
    outside = ((rgb < bound.lo) | (rgb > bound.hi)) & mask[..., None]
    if outside.any():
        y, x, c = np.argwhere(outside)[0]
        raise AssertionError(
            f"{int(outside.sum())} values outside the Cycles bound; first at pixel ({x}, {y}) channel {c}: "
            f"{rgb[y, x, c]!r} not in [{bound.lo[y, x, c]!r}, {bound.hi[y, x, c]!r}]"
        )
    err = np.abs(rgb - ref)[mask]
    bright = ref[mask] > 1e-3
    return {
        "pixels": int(mask.sum()),
        "max_abs": float(err.max()),
        "max_rel": float((err[bright] / ref[mask][bright]).max()),
        "share": bounds.share(bound, ref, rgb, mask[..., None] & (ref > 1e-6)),
        "peak": float(ref[mask].max()),
    }


def metallic_instead_of_glossy(bpy, scene, f0s) -> None:
    """In the term-matched scene just rendered, replace each sphere's Glossy BSDF (colour 1) by Cycles'
    Metallic BSDF, F82 with a white edge tint, of base colour F0, the same distribution and roughness."""
    objects = sorted((o for o in scene.objects if o.type == "MESH"), key=lambda o: o.pass_index)
    for ob, f0 in zip(objects, f0s, strict=True):
        tree = ob.active_material.node_tree
        glossy = next(n for n in tree.nodes if n.bl_idname in {"ShaderNodeBsdfGlossy", "ShaderNodeBsdfAnisotropic"})
        assert tuple(glossy.inputs["Color"].default_value)[:3] == (1.0, 1.0, 1.0)
        metal = tree.nodes.new("ShaderNodeBsdfMetallic")
        metal.distribution, metal.fresnel_type = glossy.distribution, "F82"
        metal.inputs["Base Color"].default_value = (f0, f0, f0, 1.0)
        metal.inputs["Edge Tint"].default_value = (1.0, 1.0, 1.0, 1.0)
        metal.inputs["Roughness"].default_value = glossy.inputs["Roughness"].default_value
        for link in list(glossy.outputs[0].links):
            tree.links.new(metal.outputs[0], link.to_socket)
        tree.nodes.remove(glossy)
