"""Float OpenEXR in and out through OpenImageIO (no bpy). Rows are top-down, as OIIO stores them.

Files are written under a temporary name beside the target and renamed into place, so an
interrupted write never leaves a partial file under the final name. A render goes to disk as its EXR
and a JSON record beside it (`write_render`), whichever entry point made it.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import OpenImageIO as oiio


def _atomic_path(path: Path) -> Path:
    return path.with_name(f".{path.stem}.partial-{os.getpid()}{path.suffix}")


def replace_atomically(path: Path, write) -> None:
    """Call write(tmp_path), then rename tmp_path to `path`; on any failure remove tmp_path."""
    path = Path(path)
    tmp = _atomic_path(path)
    try:
        write(tmp)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write(
    path: str | Path, pixels: np.ndarray, channels: tuple[str, ...] = ("R", "G", "B", "A"), attributes=None
) -> None:
    """Write an (H, W, C) float image as 32-bit float EXR, atomically."""
    pixels = np.ascontiguousarray(pixels, dtype=np.float32)
    h, w, c = pixels.shape

    def _write(tmp: Path) -> None:
        spec = oiio.ImageSpec(w, h, c, oiio.FLOAT)
        spec.channelnames = channels[:c]
        if c == 4:
            spec.alpha_channel = 3
        spec.attribute("compression", "zip")
        for key, value in (attributes or {}).items():
            spec.attribute(key, value)
        out = oiio.ImageOutput.create(str(tmp))
        if out is None or not out.open(str(tmp), spec):
            raise OSError(f"cannot write {tmp}: {oiio.geterror()}")
        ok = out.write_image(pixels)
        out.close()
        if not ok:
            raise OSError(f"cannot write {tmp}: {oiio.geterror()}")

    replace_atomically(Path(path), _write)


def write_render(path: str | Path, rgba, scene: dict, renderer: str, seconds: dict, settings: dict, **labels) -> None:
    """The render as float EXR and its JSON record beside it: the scene description first, so the
    record is a valid `samples/render.py --scene` input, then `labels` (the preset), the renderer, its
    settings and its times."""
    path = Path(path)
    write(path, rgba)
    record = {
        **scene,
        **labels,
        "renderer": renderer,
        "render_seconds": seconds.get("render"),
        "render": {**settings, "build_seconds": seconds.get("build")},
        "image": path.name,
    }
    text = json.dumps(record, indent=1)
    replace_atomically(path.with_suffix(".json"), lambda tmp: tmp.write_text(text))


def _subimages(path: str | Path):
    """Yield (channel names, (H, W, C) float32 pixels) for each subimage of a file."""
    inp = oiio.ImageInput.open(str(path))
    if inp is None:
        raise OSError(f"cannot read {path}: {oiio.geterror()}")
    try:
        index = 0
        while inp.seek_subimage(index, 0):
            spec = inp.spec()
            pixels = inp.read_image(index, 0, 0, spec.nchannels, oiio.FLOAT)
            yield (
                list(spec.channelnames),
                np.asarray(pixels, np.float32).reshape(spec.height, spec.width, spec.nchannels),
            )
            index += 1
    finally:
        inp.close()


def read(path: str | Path) -> np.ndarray:
    """The first image of a file as (H, W, C) float32."""
    return next(_subimages(path))[1]


CHANNEL_ORDER = "RGBAXYZW"
PASS_ALIASES = {"Object Index": "IndexOB"}  # Blender 5 renamed the pass in files


def read_passes(path: str | Path) -> dict[str, np.ndarray]:
    """A Blender multilayer EXR as {pass name: (H, W, C)}: 'Combined', 'Position', 'Normal', 'IndexOB', ...

    Channels are named 'ViewLayer.Pass.X'; Blender 4 writes them in one part, Blender 5 one part per
    pass, so they are grouped by name, whatever the layout.
    """
    channels: dict[str, dict[str, np.ndarray]] = {}
    for names, pixels in _subimages(path):
        for k, name in enumerate(names):
            _, _, rest = name.partition(".")
            pass_name, _, channel = rest.rpartition(".")
            channels.setdefault(PASS_ALIASES.get(pass_name, pass_name), {})[channel] = pixels[..., k]
    return {
        name: np.stack([chans[c] for c in sorted(chans, key=CHANNEL_ORDER.find)], axis=-1)
        for name, chans in channels.items()
    }
