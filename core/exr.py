"""Float OpenEXR in and out through OpenImageIO (no bpy). Rows are top-down, as OIIO stores them.

Files are written under a temporary name beside the target and renamed into place, so an
interrupted write never leaves a partial file under the final name. A render goes to disk as its EXR
and a JSON record beside it (`write_render`), whichever entry point made it, committed as one unit
(`commit_pair`): an EXR without its JSON is an unfinished write, which readers take for absent.

A temporary is named `.STEM.partial-PID.EXT`: SIGINT and SIGTERM during a write remove it; a process
killed outright (SIGKILL) leaves it, and the next write into that folder removes it once its process is
gone. `cannot_write` says, before any work, why a write would fail where that can be known beforehand.
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import signal
import tempfile
import threading
from collections.abc import Callable
from pathlib import Path

import numpy as np
import OpenImageIO as oiio

TEMPORARY = re.compile(r"^\..+\.partial-(\d+)(\.[^.]*)?$")


def _temporary(path: Path) -> Path:
    return path.with_name(f".{path.stem}.partial-{os.getpid()}{path.suffix}")


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process
        return True
    return True


def remove_stale_temporaries(folder: Path) -> None:
    """Remove the temporaries that writes of processes now gone left in `folder` (only a SIGKILL does)."""
    try:
        names = [entry.name for entry in os.scandir(folder)]
    except OSError:  # not there yet, or not readable: the write itself will say so
        return
    for name in names:
        match = TEMPORARY.match(name)
        if match and not _alive(int(match.group(1))):
            (Path(folder) / name).unlink(missing_ok=True)


def cannot_write_in(folder: Path) -> str | None:
    """Why no file can be made in `folder`, or None. A folder not there yet is fine where the nearest existing
    one above it can take it (the caller makes it); that one must be a folder in which a file can be created
    (tried: a file with no name, O_TMPFILE, or one removed at once), whatever permissions or mount say."""
    existing = _existing(folder)
    if existing.is_symlink():
        return f"{existing} is a symbolic link to nothing"
    if not existing.is_dir():
        return f"{existing} is not a folder"
    try:
        with tempfile.TemporaryFile(dir=existing):
            pass
    except OSError as err:
        return f"cannot write in {existing}: {err.strerror or err}"
    return None


def _existing(folder: Path) -> Path:
    """`folder`, or the nearest folder above it that exists (a dangling symbolic link stops the walk)."""
    existing = Path(folder)
    while not os.path.lexists(existing) and existing != existing.parent:
        existing = existing.parent
    return existing


def cannot_name(path: Path) -> str | None:
    """Why the file system or OpenImageIO cannot take `path`'s name, or None: OpenImageIO takes UTF-8 names
    only, and the temporary `.STEM.partial-PID.EXT` must fit the folder's NAME_MAX (255 bytes on most)."""
    try:
        size = len(_temporary(path).name.encode("utf-8"))
    except UnicodeEncodeError:
        return f"{path.name!r} is not valid UTF-8 (OpenImageIO reads and writes UTF-8 names only)"
    try:
        limit = os.pathconf(_existing(path.parent), "PC_NAME_MAX")
    except (OSError, ValueError):
        limit = 255
    if size > limit:
        extra = size - len(path.name.encode("utf-8"))
        return f"a name of {size - extra} bytes; at most {limit - extra} here ({limit} less {extra} for the temporary)"
    return None


def cannot_write(paths) -> str | None:
    """Why one of `paths` cannot be written (atomically, by this module), or None: each needs a name the file
    system takes (cannot_name), none may be a folder or a read-only file (replacing it would defeat its
    mode), and each one's folder must take a new file (cannot_write_in)."""
    tried = {}
    for path in map(Path, paths):
        reason = cannot_name(path)
        if reason:
            return reason
        if path.is_dir():
            return f"{path} is a folder"
        if path.is_file() and not path.stat().st_mode & 0o222:
            return f"{path} is read-only"
        folder = path.parent
        if folder not in tried:
            tried[folder] = cannot_write_in(folder)
        if tried[folder]:
            return tried[folder]
    return None


def _raise_exit(signum, frame):
    raise SystemExit(128 + signum)


@contextlib.contextmanager
def _terminations_raise():
    """While temporaries exist, SIGTERM and SIGHUP raise SystemExit (SIGINT raises KeyboardInterrupt already),
    so the cleanup of the write runs; a handler someone else installed, or an ignored signal, is left alone.
    Python runs signal handlers on the main thread only, so elsewhere this does nothing."""
    saved = {}
    if threading.current_thread() is threading.main_thread():
        for sig in (signal.SIGTERM, signal.SIGHUP):
            if signal.getsignal(sig) is signal.SIG_DFL:
                saved[sig] = signal.signal(sig, _raise_exit)
    try:
        yield
    finally:
        for sig, handler in saved.items():
            signal.signal(sig, handler)


def replace_atomically(path: Path, write: Callable[[Path], None]) -> None:
    """Call write(tmp_path), then rename tmp_path to `path`; on any failure or interruption remove tmp_path."""
    path = Path(path)
    remove_stale_temporaries(path.parent)
    tmp = _temporary(path)
    with _terminations_raise():
        try:
            write(tmp)
            os.replace(tmp, path)
        except BaseException:
            tmp.unlink(missing_ok=True)
            raise


def commit_pair(image: Path, write_image: Callable[[Path], None], record: Path, text: str) -> None:
    """Write an image and its JSON record as one unit. Both temporaries are written first; then the old
    record goes, the image is renamed into place, then the record. Each state in between is an image
    without its record, which readers take for absent: a new image never stands beside an old record,
    nor an old image beside a new one."""
    image, record = Path(image), Path(record)
    remove_stale_temporaries(image.parent)
    tmp_image, tmp_record = _temporary(image), _temporary(record)
    with _terminations_raise():
        try:
            write_image(tmp_image)
            tmp_record.write_text(text)
            record.unlink(missing_ok=True)
            os.replace(tmp_image, image)
            os.replace(tmp_record, record)
        except BaseException:
            tmp_image.unlink(missing_ok=True)
            tmp_record.unlink(missing_ok=True)
            raise


def write_exr(
    path: str | Path, pixels: np.ndarray, channels: tuple[str, ...] = ("R", "G", "B", "A"), attributes=None
) -> None:
    """Write an (H, W, C) float image as 32-bit float EXR at `path` itself (not atomically: see write)."""
    pixels = np.ascontiguousarray(pixels, dtype=np.float32)
    h, w, c = pixels.shape
    spec = oiio.ImageSpec(w, h, c, oiio.FLOAT)
    spec.channelnames = channels[:c]
    if c == 4:
        spec.alpha_channel = 3
    spec.attribute("compression", "zip")
    for key, value in (attributes or {}).items():
        spec.attribute(key, value)
    out = oiio.ImageOutput.create(str(path))
    if out is None or not out.open(str(path), spec):
        raise OSError(f"cannot write {path}: {oiio.geterror()}")
    ok = out.write_image(pixels)
    error = out.geterror()  # the file's own (a full disk, a file-size limit): close() clears it
    out.close()
    if not ok:
        raise OSError(f"cannot write {path}: {' '.join(error.split()) or oiio.geterror()}")


def write(
    path: str | Path, pixels: np.ndarray, channels: tuple[str, ...] = ("R", "G", "B", "A"), attributes=None
) -> None:
    """Write an (H, W, C) float image as 32-bit float EXR, atomically."""
    replace_atomically(Path(path), lambda tmp: write_exr(tmp, pixels, channels, attributes))


def write_render(path: str | Path, rgba, scene: dict, renderer: str, seconds: dict, settings: dict, **labels) -> None:
    """The render as float EXR and its JSON record beside it, committed as one unit (commit_pair): the
    scene description first, so the record is a valid `samples/render.py --scene` input, then `labels`
    (the preset), the renderer, its settings and its times."""
    path = Path(path)
    record = {
        **scene,
        **labels,
        "renderer": renderer,
        "render_seconds": seconds.get("render"),
        "render": {**settings, "build_seconds": seconds.get("build")},
        "image": path.name,
    }
    text = json.dumps(record, indent=1)
    commit_pair(path, lambda tmp: write_exr(tmp, rgba), path.with_suffix(".json"), text)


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
            if pixels is None:  # a file cut short: its header reads, its pixels do not
                raise OSError(f"cannot read {path}: {' '.join(inp.geterror().split()) or 'no pixels'}")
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
