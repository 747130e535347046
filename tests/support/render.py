"""Node renders beside their references: the node path as the panel's live groups and as the `nodes`
renderer ships it, the numpy model on a render's own passes, the derived bound of each pixel
(core/bounds.py), and a scene through every path that renders the local model."""

import copy

import numpy as np

from illumination_lab.core import bounds, presets, reference, whitted
from illumination_lab.core.scene import Camera, Light, Scene
from illumination_lab.renderers.emission import render_nodes
from illumination_lab.renderers.registry import RENDERERS


def render_live(desc, **options):
    """The node path through the live groups (the panel's), read back with describe()."""
    return render_nodes(desc, graphs="live", **options)


# The node path as the live groups (what the panel edits) and as what the `nodes` renderer ships.
NODE_PATHS = {"live": render_live, "shipped": RENDERERS["nodes"].run}


def render_nodes_in_place(bpy=None):
    """Render the lab scene as it is now (after an edit), without rebuilding it (needs bpy imported)."""
    from illumination_lab.addon import build, describe
    from illumination_lab.renderers.passes import render_passes
    from illumination_lab.renderers.result import Result

    scene = build.lab_scene()
    passes, seconds = render_passes(scene)
    return Result(passes.pop("rgba"), describe.describe(scene), {"build": 0.0, "render": seconds}, {}, passes)


def renumbered(index: np.ndarray, names: list[str], desc: Scene) -> np.ndarray:
    """An object-index pass that numbers the objects `names` renumbered to `desc.objects`, matched by
    name; -1 where no object is."""
    order = [o.name for o in desc.objects]
    return np.array([order.index(n) for n in names] + [-1])[index]


def in_order_of(result, desc: Scene) -> np.ndarray:
    """A node render's object-index pass renumbered to `desc.objects` (the live path numbers the
    read-back's objects, sorted by name; the shipped path `desc`'s own)."""
    return renumbered(result.passes["index"], [o.name for o in result.scene.objects], desc)


def model_on_passes(desc: Scene, passes: dict, names: list[str]) -> np.ndarray:
    """The numpy model of `desc` on a render's Position and Normal passes, its object index numbering
    the objects `names`."""
    P, N = passes["Position"].astype(float), passes["Normal"].astype(float)
    return reference.shade_passes(desc, P, N, renumbered(passes["index"], names, desc))


def node_and_references(desc: Scene, path: str = "live"):
    """(node result, reference on Blender's passes, analytic reference, mask of pixels the node path covered).

    Both references are of the input description `desc`, never of what Blender reads back, so a mistake
    made on both sides of build and describe cannot cancel out."""
    result = NODE_PATHS[path](copy.deepcopy(desc))
    return result, shade_passes_of(desc, result), reference.render(desc), result.rgba[..., 3] > 0


def light_of(desc: Scene, name: str) -> Light:
    return next(li for li in desc.lights if li.name == name)


def max_error(a: np.ndarray, b: np.ndarray, mask: np.ndarray) -> float:
    return float(np.abs(a[..., :3] - b[..., :3])[mask].max())


def shade_passes_of(desc: Scene, result) -> np.ndarray:
    """The reference of `desc` on the passes of a node render `result` (objects matched by name)."""
    return model_on_passes(desc, result.passes, [o.name for o in result.scene.objects])


def passes_bound(result, desc: Scene | None = None):
    """The derived interval of each pixel of a node render over its own passes (core/bounds.py), for the
    description `desc` (the input description; by default the result's own, for the live groups the
    scene read back), its objects matched by name."""
    desc = desc or result.scene
    p = result.passes
    P, N = p["Position"].astype(float), p["Normal"].astype(float)
    return bounds.passes_bound(desc, P, N, in_order_of(result, desc))


def assert_within_bound(result, desc: Scene | None = None) -> float:
    """Assert every covered pixel of a node render lies in its derived interval; return the largest share
    of the bound an error takes (bounds.share)."""
    desc = desc or result.scene
    bound = passes_bound(result, desc)
    covered = result.rgba[..., 3] > 0
    rgb = result.rgba[..., :3].astype(float)
    outside = ((rgb < bound.lo) | (rgb > bound.hi)) & covered[..., None]
    if outside.any():
        y, x, c = np.argwhere(outside)[0]
        raise AssertionError(
            f"{int(outside.sum())} values outside the derived bound; first at pixel ({x}, {y}) channel {c}: "
            f"{rgb[y, x, c]!r} not in [{bound.lo[y, x, c]!r}, {bound.hi[y, x, c]!r}]"
        )
    return bounds.share(bound, shade_passes_of(desc, result)[..., :3].astype(float), rgb, covered)


def one_camera(res=(48, 24)) -> Camera:
    """The slides' front camera, at the small size of the edge cases' scenes."""
    return presets.front_camera(res)


def every_path(bpy, desc: Scene, *, whitted_ok: bool = True) -> dict[str, np.ndarray]:
    """The image of `desc` from every path that renders the local model, plus node-vs-passes checks."""
    live = render_live(desc)
    constant = RENDERERS["nodes"].run(desc)
    p = live.passes
    on_passes = reference.shade_passes(live.scene, p["Position"].astype(float), p["Normal"].astype(float), p["index"])
    out = {"live": live.rgba, "constant": constant.rgba, "passes": on_passes, "analytic": reference.render(desc)}
    if whitted_ok:  # Whitted at depth 1 is the local model with shadow rays (S17)
        out["whitted"] = whitted.render(desc, depth=1)[0]
        shadowed = reference.render(desc, shadows=True)
        scale = max(1.0, float(np.abs(shadowed).max()))
        assert np.abs(out["whitted"] - shadowed).max() <= 1e-6 * scale
    for name, img in out.items():
        assert np.isfinite(img).all(), name
    assert_within_bound(live)  # and so within the bound's width of each other
    assert_within_bound(constant)
    return out
