"""The scene descriptions the benchmark renders."""

from illumination_lab.core import presets
from illumination_lab.core.scene import Scene


def scene(preset: str, size: int, height: int | None = None) -> Scene:
    """The preset's scene at size x size pixels (size x height where given)."""
    return presets.get(preset).scene((size, size if height is None else height))


def tessellated(desc: Scene, segments: int) -> Scene:
    """`desc` with every sphere at `segments` segments and half as many rings."""
    for ob in desc.objects:
        if ob.shape == "sphere":
            ob.segments, ob.rings = segments, segments // 2
    return desc
