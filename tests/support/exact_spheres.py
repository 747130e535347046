"""The checks that a render shows exact spheres: Cycles' sphere primitives (each pixel the exact sphere's
point, on a ray through the pixel's centre) and the shader's analytic spheres (nodes/sphere.py) within
core/bounds.exact_spheres_bound."""

import numpy as np

from illumination_lab.core import bounds, proxy, reference
from illumination_lab.core.camera import frame
from illumination_lab.core.scene import Camera, Scene
from support.render import assert_within_bound, max_error

# Cycles' one sample a pixel lies within half its narrowest box filter (0.01 px) of the pixel centre.
SAMPLE_OFFSET = 0.005
UNIT = 2.0**-24  # float32's unit roundoff


def primitive_surface_bound(desc: Scene, ob) -> float:
    """How far a point Cycles' float32 intersection writes may lie off the exact sphere: the hit o + t d is
    formed from the camera at o (t <= |o - C| + r), d a float32 unit vector (1 u relative, times t), t from a
    float32 quadratic (4 u of t), the sum and the pass's float32 store (1 u of |P| each, |P| <= |C| + r), and
    Cycles' float32 copies of C and r and of the ray moved to the object (1 u of |C| + r, 1 u of t), and the
    check's |P - C| in float64; 8 u of (t + |P|) covers them with margin (docs/conventions.md)."""
    reach = np.linalg.norm(frame(desc.camera)[0] - ob.center) + ob.radius
    return 8.0 * UNIT * (reach + np.linalg.norm(ob.center) + ob.radius)


def pixel_rays(camera: Camera):
    """Each pixel centre's ray in Cycles' camera space: origin (H, W, 3), unit direction (H, W, 3), and how
    far one pixel spans at depth z (pitch z for a perspective camera, pitch for an orthographic one)."""
    a, b, pitch = proxy.pixel_centres(camera)
    if camera.type == "ORTHO":
        origin = np.concatenate([a * pitch, b * pitch, np.zeros_like(a)], axis=-1)
        return origin, np.broadcast_to([0.0, 0.0, 1.0], origin.shape), lambda z: pitch
    q = np.concatenate([a * pitch, b * pitch, np.ones_like(a)], axis=-1)
    return np.zeros_like(q), q / np.linalg.norm(q, axis=-1, keepdims=True), lambda z: pitch * z


def check_primitives(result, outlines: bool = True) -> int:
    """Every pixel Cycles shows on a sphere primitive is the exact sphere's point, on a ray through the
    pixel's centre: on the surface and with the radial normal to the float32 bound above, and projecting
    to within SAMPLE_OFFSET px of the centre (plus that bound in pixels: the stored point's own error).
    Coverage is the analytic coverage on every pixel but those showing a sphere left a mesh: with
    `outlines`, wherever the centre's ray passes farther than 2 SAMPLE_OFFSET px from a sphere's outline
    (the sample lies up to sqrt(2) SAMPLE_OFFSET px off the centre, and a ray's distance from the sphere's
    centre moves by at most its own displacement, one pixel being span(depth) at the closest approach);
    else one pixel in from every edge of the reference's image. Returns the pixels checked on primitives."""
    desc = result.scene
    shown = np.where(result.rgba[..., 3] > 0, result.passes["index"], -1)
    expected = reference.geometry(desc)["index"]
    origin, d, span = pixel_rays(desc.camera)
    a, b, pitch = proxy.pixel_centres(desc.camera)
    ortho = desc.camera.type == "ORTHO"
    rims, meshes, checked = np.zeros(shown.shape, bool), [], 0
    for k, ob in enumerate(desc.objects):
        if ob.shape != "sphere":
            continue
        c = proxy.camera_point(desc.camera, ob.center) - origin
        along = np.sum(c * d, axis=-1)
        miss = np.linalg.norm(c - along[..., None] * d, axis=-1) - ob.radius  # the centre ray outside the rim
        rims |= np.abs(miss) <= 2.0 * SAMPLE_OFFSET * span(along)
        if ob.name not in result.settings["sphere_primitives"]:
            meshes.append(k)
            continue
        on = shown == k
        P = result.passes["Position"][on].astype(float)
        N = result.passes["Normal"][on].astype(float)
        bound = primitive_surface_bound(desc, ob)
        assert np.all(np.abs(np.linalg.norm(P - ob.center, axis=-1) - ob.radius) <= bound), ob.name
        assert np.all(np.linalg.norm(N - (P - ob.center) / ob.radius, axis=-1) <= bound / ob.radius + 4 * UNIT)
        if on.any():
            seen = np.stack([proxy.camera_point(desc.camera, p) for p in P])
            scale = pitch if ortho else seen[:, 2] * pitch
            off_x = np.abs(seen[:, 0] / scale - a[on][:, 0])
            off_y = np.abs(seen[:, 1] / scale - b[on][:, 0])
            assert np.all(np.maximum(off_x, off_y) <= SAMPLE_OFFSET + bound / scale), ob.name
        checked += int(on.sum())
    judged = ~np.isin(shown, meshes) & ~np.isin(expected, meshes)
    if outlines:
        judged &= ~rims
    else:
        padded = np.pad(expected, 1, mode="edge")
        h, w = expected.shape
        judged &= np.all([padded[y : y + h, x : x + w] == expected for y in range(3) for x in range(3)], axis=0)
    differ = (shown != expected) & judged
    assert not differ.any(), f"{int(differ.sum())} pixels show another object, first at {tuple(np.argwhere(differ)[0])}"
    return checked


def check_exact(result) -> dict:
    """Assert the render shows the analytic reference: coverage and object at every pixel whose float32
    hit is certain (but where either shows a sphere left tessellated), every value on an exact sphere
    inside its derived bound, every other covered pixel inside the passes bound. Returns the figures the
    docs report."""
    desc = result.scene
    bound, bounded, uncertain = bounds.exact_spheres_bound(desc)
    expected = reference.geometry(desc)["index"]
    shown = np.where(result.rgba[..., 3] > 0, result.passes["index"], -1)
    exact = proxy.exact_materials(desc)
    meshes = [k for k, ob in enumerate(desc.objects) if ob.shape != "plane" and ob.material not in exact]
    differ = (shown != expected) & ~uncertain & ~np.isin(shown, meshes) & ~np.isin(expected, meshes)
    assert not differ.any(), f"{int(differ.sum())} pixels show another object than the reference, first at " + str(
        tuple(np.argwhere(differ)[0][::-1])
    )
    assert bounded.any()
    rgb = result.rgba[..., :3].astype(float)
    outside = ((rgb < bound.lo) | (rgb > bound.hi)) & (bounded & (shown == expected))[..., None]
    if outside.any():
        y, x, c = np.argwhere(outside)[0]
        raise AssertionError(
            f"{int(outside.sum())} values outside the exact spheres' bound; first at pixel ({x}, {y}) channel {c}: "
            f"{rgb[y, x, c]!r} not in [{bound.lo[y, x, c]!r}, {bound.hi[y, x, c]!r}]"
        )
    assert_within_bound(result)  # and every pixel, planes included, on its own points (the AOVs for spheres)
    analytic = reference.render(desc)
    return {"uncertain": int(uncertain.sum()), "error": max_error(result.rgba, analytic, bounded & ~uncertain)}
