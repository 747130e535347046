"""Helpers the Blender tests share: node renders beside their references, and silhouette masks."""

import numpy as np

from illumination_lab.addon.renderers import render_nodes
from illumination_lab.core import reference
from illumination_lab.core.metrics import interior  # noqa: F401  (re-exported for the tests)


def node_and_references(desc):
    """(node result, reference on Blender's passes, analytic reference, mask of pixels the node path covered)."""
    result = render_nodes(desc)
    p = result.passes
    on_passes = reference.shade_passes(result.scene, p["Position"].astype(float), p["Normal"].astype(float), p["index"])
    analytic = reference.render(result.scene)
    return result, on_passes, analytic, result.rgba[..., 3] > 0


def max_error(a: np.ndarray, b: np.ndarray, mask: np.ndarray) -> float:
    return float(np.abs(a[..., :3] - b[..., :3])[mask].max())
