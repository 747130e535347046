"""Scene descriptions as files hold them, and changes to them: the presets' descriptions in their JSON
form, every path into them, a value replaced, dropped or added at a path."""

import copy
import functools
import json

from illumination_lab.core import presets
from illumination_lab.core.scene import Scene


def json_form(desc: Scene) -> dict:
    """The description as a file holds it: vectors and matrix rows as lists (to_dict keeps tuples)."""
    return json.loads(json.dumps(desc.to_dict()))


BASES = {name: json_form(presets.get(name).scene((16, 8))) for name in ("shadows", "shading", "multi-light")}


def json_paths(d, prefix=()):
    """Every path into nested mappings and lists, containers included."""
    items = d.items() if isinstance(d, dict) else enumerate(d) if isinstance(d, list) else ()
    for k, v in items:
        yield (*prefix, k)
        yield from json_paths(v, (*prefix, k))


def mutate(base: dict, path: tuple, how: str, value=None) -> dict:
    """A copy of `base` with the value at `path` replaced or dropped (a key of a mapping, an element of a
    list), or with `value` added beside it (a new key, an element appended)."""
    d = copy.deepcopy(base)
    target = d
    for key in path[:-1]:
        target = target[key]
    if how == "replace":
        target[path[-1]] = value
    elif how == "drop":
        del target[path[-1]]
    elif isinstance(target, dict):
        target[f"extra_{path[-1]}"] = value
    else:
        target.append(value)
    return d


def value_at(d, path: tuple):
    return functools.reduce(lambda target, key: target[key], path, d)
