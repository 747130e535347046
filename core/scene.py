"""The scene description: everything a render shows, as plain data (no bpy).

One format serves the presets, the Blender scene builder, the JSON written beside every render and
the reference renderer. `Scene.from_dict` is the single gate every entry point passes through: bad
input raises `SceneError` naming the parameter, the value and what is allowed.
"""

from __future__ import annotations

import math
import os
import stat
from dataclasses import asdict, dataclass, field

from . import parameters, reflection


class SceneError(ValueError):
    """A scene description that cannot be rendered; the message says which value and why."""


Vec3 = tuple[float, float, float]

MESH_FACES = 4096  # largest polygon mesh (segments x rings) a scene may hold
MIN_LENGTH = 1.0e-4  # the smallest radius, plane side or checker square

# What a render adds beside the scene in its JSON record; accepted (and ignored) when read back.
RECORD_KEYS = {"preset", "renderer", "render_seconds", "render", "blender", "image"}
# The most a scene file may hold: 4000 times the largest record a preset writes (model-ladder, 3.9 kB), so a
# file of any scene the gate can build fits, and reading and parsing it takes well under a second.
MAX_FILE_BYTES = 16 * 2**20
LEGACY_SHADING = {"phong": "per-pixel"}  # files written before S15's shading was named apart from Phong's S5


@dataclass
class Camera:
    """Blender's convention: `matrix_world` row-major, the camera looks along its local -Z."""

    matrix_world: tuple[tuple[float, ...], ...]
    type: str = "PERSP"
    fov_x: float = 2.0 * math.atan(0.4)
    ortho_scale: float = 8.0
    resolution: tuple[int, int] = (512, 256)
    clip_start: float = 0.1


@dataclass(init=False)
class Material:
    """The slides' coefficients (core/parameters.py COEFFICIENTS and RAY), the shading (S13-S15), a
    reflection model per term (core/reflection) and those models' parameters.

    Built from keywords, every value defaulting to its parameter's default: Material(ka=0.4, ks=0.8,
    n=20) gives Phong's n to `params`, which holds exactly the chosen models' parameters; `m.n` reads
    it back. Values are not validated here: `Scene.from_dict` is the gate.
    """

    ka: float
    kd: float
    ks: float
    Od: Vec3
    Os: Vec3
    ki: float
    checker: float
    Od2: Vec3
    kr: float
    kt: float
    ior: float
    shading: str
    diffuse: str
    specular: str
    params: dict[str, float]

    def __init__(self, *, shading="per-pixel", diffuse=None, specular=None, params=None, **values):
        for key, p in parameters.MATERIAL.items():
            setattr(self, key, values.pop(key, p.default))
        self.shading = shading
        self.diffuse = diffuse or reflection.DEFAULT["diffuse"]
        self.specular = specular or reflection.DEFAULT["specular"]
        own = reflection.params_of(self.diffuse, self.specular)
        given = {**(params or {}), **values}
        unknown = sorted(set(given) - set(own))
        if unknown:
            raise TypeError(f"Material: {unknown} are not parameters of {self.diffuse!r} or {self.specular!r}")
        self.params = {key: given.get(key, p.default) for key, p in own.items()}

    def __getattr__(self, key):  # a model parameter, e.g. m.n
        params = self.__dict__.get("params", {})
        if key in params:
            return params[key]
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {key!r}")

    def with_models(self, **models: str) -> Material:
        """A copy using other reflection models (diffuse=..., specular=...): the parameters the new pair
        shares with the old keep their values, the rest take their defaults."""
        chosen = {t: models.get(t, getattr(self, t)) for t in reflection.TERMS}
        own = reflection.params_of(*chosen.values())
        coefficients = {k: getattr(self, k) for k in parameters.MATERIAL}
        kept = {k: v for k, v in self.params.items() if k in own}
        return Material(shading=self.shading, **chosen, params=kept, **coefficients)

    def to_dict(self) -> dict:
        """Flat, as in a scene file: the models' parameters beside the coefficients."""
        d = asdict(self)
        params = d.pop("params")
        return {**d, **params}


@dataclass
class Object:
    name: str
    material: str
    shape: str = "sphere"
    center: Vec3 = (0.0, 0.0, 0.0)
    radius: float = 1.0
    segments: int = 256  # tessellation: of the Blender mesh only for a sphere, of both for a mesh
    rings: int = 128
    size: float = 10.0  # side of a plane


@dataclass
class Light:
    name: str
    type: str = "point"
    location: Vec3 = (0.0, 0.0, 0.0)
    direction: Vec3 = (0.0, 0.0, -1.0)  # where a directional or spot light points
    color: Vec3 = (1.0, 1.0, 1.0)  # I_L per channel
    c1: float = parameters.LIGHT["c1"].default
    c2: float = parameters.LIGHT["c2"].default
    c3: float = parameters.LIGHT["c3"].default
    spot_angle: float = parameters.SPOT_ANGLE.default
    spot_exponent: float = parameters.LIGHT["spot_exponent"].default


@dataclass
class Fog:
    enabled: bool = False
    z_a: float = parameters.FOG["z_a"].default
    z_b: float = parameters.FOG["z_b"].default
    s_a: float = parameters.FOG["s_a"].default
    s_b: float = parameters.FOG["s_b"].default
    color: Vec3 = parameters.FOG_COLOR.default


@dataclass
class Options:
    intrinsic: bool = False
    ambient: bool = True
    diffuse: bool = True
    specular: bool = True
    attenuation: bool = False
    saturation: str = "clamp"


@dataclass
class Scene:
    camera: Camera
    objects: list[Object] = field(default_factory=list)
    materials: dict[str, Material] = field(default_factory=dict)
    lights: list[Light] = field(default_factory=list)
    ambient: Vec3 = parameters.AMBIENT.default
    fog: Fog = field(default_factory=Fog)
    options: Options = field(default_factory=Options)

    def to_dict(self) -> dict:
        d = asdict(self)
        d["materials"] = {key: m.to_dict() for key, m in self.materials.items()}
        return d

    @classmethod
    def from_dict(cls, data: object) -> Scene:
        """Validate `data` (parsed JSON) and build the scene; raises SceneError."""
        d = _mapping(data, "scene")
        _known(d, {"camera", "objects", "materials", "lights", "ambient", "fog", "options", *RECORD_KEYS}, "scene")
        materials = {
            _name(name, f"materials: key {_show(name)}"): _material(m, f"materials[{_show(name)}]")
            for name, m in _mapping(d.get("materials", {}), "materials").items()
        }
        objects = [_object(o, f"objects[{i}]", materials) for i, o in enumerate(_list(d.get("objects", []), "objects"))]
        lights = [_light(li, f"lights[{i}]") for i, li in enumerate(_list(d.get("lights", []), "lights"))]
        seen: dict[str, str] = {}  # objects and lights share Blender's object names: one would be renamed
        for where, name in [(f"objects[{i}]", o.name) for i, o in enumerate(objects)] + [
            (f"lights[{i}]", li.name) for i, li in enumerate(lights)
        ]:
            if name in seen:
                raise SceneError(f"{where}.name = {_show(name)} is taken by {seen[name]}; names must be unique")
            seen[name] = where
        shapes: dict[str, str] = {}
        for i, o in enumerate(objects):
            if materials[o.material].shading != "per-pixel" and o.shape != "mesh":
                raise SceneError(
                    f"objects[{i}].shape = {o.shape!r}: material {o.material!r} has "
                    f"{materials[o.material].shading} shading, which shades polygons; it needs shape 'mesh'"
                )
            if o.shape == "mesh" and o.segments * o.rings > MESH_FACES:
                raise SceneError(
                    f"objects[{i}]: a mesh of {o.segments} x {o.rings} = {o.segments * o.rings} faces; at most "
                    f"{MESH_FACES} (the reference ray-casts every polygon)"
                )
            if (shapes.setdefault(o.material, o.shape) == "mesh") != (o.shape == "mesh"):
                raise SceneError(f"objects[{i}]: material {o.material!r} is used by both a mesh and a {o.shape}")
        return cls(
            camera=_camera(d.get("camera"), "camera"),
            objects=objects,
            materials=materials,
            lights=lights,
            ambient=_vec(d.get("ambient", parameters.AMBIENT.default), "ambient", parameters.AMBIENT),
            fog=_fog(d.get("fog", {}), "fog"),
            options=_options(d.get("options", {}), "options"),
        )


def with_setting(desc: Scene, material: str, key: str, value) -> Scene:
    """`desc` with material `material`'s (every material's for "*") `key` set to `value`, through the gate
    (SceneError names what is wrong). Setting `diffuse` or `specular` changes that term's reflection model,
    keeping the parameters the two models share (Material.with_models)."""
    if material != "*" and material not in desc.materials:
        raise SceneError(f"materials[{material!r}]: no such material; known: {sorted(desc.materials)}")
    d = desc.to_dict()
    for name, m in desc.materials.items():
        if material not in ("*", name):
            continue
        if key in reflection.TERMS and isinstance(value, str) and value in reflection.of_term(key):
            d["materials"][name] = m.with_models(**{key: value}).to_dict()
        else:
            d["materials"][name][key] = value
    return Scene.from_dict(d)


# -- validation helpers: each names the offending path, value and allowed range -------------------


def _mapping(v: object, where: str) -> dict:
    if not isinstance(v, dict):
        raise SceneError(f"{where}: expected an object (mapping), got {_show(v)}")
    return v


def _list(v: object, where: str) -> list:
    if not isinstance(v, list | tuple):
        raise SceneError(f"{where}: expected a list, got {_show(v)}")
    return list(v)


def _known(d: dict, allowed: set[str], where: str) -> None:
    unknown = [k for k in d if k not in allowed]
    if unknown:
        shown = [_show(k, 30) for k in unknown[:3]] + ([f"and {len(unknown) - 3} more"] if len(unknown) > 3 else [])
        raise SceneError(f"{where}: unknown key(s) [{', '.join(shown)}]; allowed: {sorted(allowed)}")


def _show(v: object, width: int = 60) -> str:
    text = _brief(v, 3)
    return text if len(text) <= width else text[: width - 3] + "..."


def _brief(v: object, depth: int) -> str:
    """repr(v), cut short: repr fails on integers past 4300 digits and recurses through deep containers."""
    if isinstance(v, int) and not isinstance(v, bool) and v.bit_length() > 64:
        return f"{'-' if v < 0 else ''}an integer of about {int(v.bit_length() * math.log10(2)) + 1} digits"
    if isinstance(v, dict):
        inner = [f"{_brief(k, 0)}: {_brief(x, depth - 1)}" for k, x in list(v.items())[:4]] if depth else []
        return "{" + ", ".join(inner + ["..."] * (len(v) > len(inner))) + "}"
    if isinstance(v, list | tuple):
        inner = [_brief(x, depth - 1) for x in v[:4]] if depth else []
        return "[" + ", ".join(inner + ["..."] * (len(v) > len(inner))) + "]"
    return repr(v[:61]) if isinstance(v, str) else repr(v)


def _num(v: object, where: str, lo: float = -math.inf, hi: float = math.inf) -> float:
    if isinstance(v, bool) or not isinstance(v, int | float):
        raise SceneError(f"{where}: expected a number, got {_show(v)}")
    try:
        x = float(v)
    except OverflowError:  # an integer too large for a float
        x = math.inf
    if not math.isfinite(x) or not lo <= x <= hi:
        raise SceneError(f"{where} = {_show(v)} is out of range; allowed [{lo:g}, {hi:g}]")
    return x


def _int(v: object, where: str, lo: int, hi: int) -> int:
    if isinstance(v, bool) or not isinstance(v, int):
        raise SceneError(f"{where}: expected an integer, got {_show(v)}")
    if not lo <= v <= hi:
        raise SceneError(f"{where} = {_show(v)} is out of range; allowed [{lo}, {hi}]")
    return v


def _bool(v: object, where: str) -> bool:
    if not isinstance(v, bool):
        raise SceneError(f"{where}: expected true or false, got {_show(v)}")
    return v


NAME_BYTES = 63  # Blender 4.2 to 4.5 cut a datablock name to 63 bytes of UTF-8


def _name(v: object, where: str) -> str:
    """A name Blender keeps as it is: text, not empty, printable, at most 60 characters and 63 bytes."""
    ok = isinstance(v, str) and 0 < len(v) <= 60 and v.isprintable()
    try:
        ok = ok and len(v.encode("utf-8")) <= NAME_BYTES
    except UnicodeEncodeError:  # a lone surrogate (JSON "\ud800"): not text bpy can take
        ok = False
    if not ok:
        raise SceneError(
            f"{where}: expected a printable name of 1 to 60 characters (at most {NAME_BYTES} bytes), got {_show(v)}"
        )
    return v


def _choice(v: object, where: str, choices: tuple[str, ...]) -> str:
    if v not in choices:
        raise SceneError(f"{where} = {_show(v)} is not one of {list(choices)}")
    return v


def _vec(v: object, where: str, param: parameters.Param | None = None, n: int = 3) -> tuple[float, ...]:
    items = _list(v, where)
    if len(items) != n:
        raise SceneError(f"{where}: expected {n} numbers, got {_show(v)}")
    lo, hi = (param.min, param.max) if param else (-1.0e6, 1.0e6)
    return tuple(_num(x, f"{where}[{i}]", lo, hi) for i, x in enumerate(items))


def _param(d: dict, table: dict[str, parameters.Param], key: str, where: str):
    p = table[key]
    v = d.get(key, p.default)
    return _vec(v, f"{where}.{key}", p) if p.size > 1 else _num(v, f"{where}.{key}", p.min, p.max)


def _material(v: object, where: str) -> Material:
    d = _mapping(v, where)
    shading = d.get("shading", "per-pixel")
    if isinstance(shading, str):
        shading = LEGACY_SHADING.get(shading, shading)
    shading = _choice(shading, f"{where}.shading", parameters.SHADINGS)
    models = {
        term: _choice(d.get(term, reflection.DEFAULT[term]), f"{where}.{term}", tuple(reflection.of_term(term)))
        for term in reflection.TERMS
    }
    own = reflection.params_of(models["diffuse"], models["specular"])
    _known(d, {*parameters.MATERIAL, "shading", *reflection.TERMS, *own}, where)
    values = {k: _param(d, parameters.MATERIAL, k, where) for k in parameters.MATERIAL}
    params = {k: _param(d, own, k, where) for k in own}
    m = Material(shading=shading, **models, params=params, **values)
    if 0.0 < m.checker < MIN_LENGTH:  # squares this small divide a position past float range (inf, then NaN)
        raise SceneError(
            f"{where}.checker = {m.checker:g}: 0 (no checker) or a square's side in "
            f"[{MIN_LENGTH:g}, {parameters.MATERIAL['checker'].max:g}]"
        )
    return m


def _object(v: object, where: str, materials: dict[str, Material]) -> Object:
    d = _mapping(v, where)
    _known(d, {"name", "material", "shape", "center", "radius", "segments", "rings", "size"}, where)
    name = _name(d.get("name"), f"{where}.name")
    material = d.get("material")
    if not isinstance(material, str) or material not in materials:
        raise SceneError(f"{where}.material = {_show(material)} names no entry of materials {_show(sorted(materials))}")
    return Object(
        name=name,
        material=material,
        shape=_choice(d.get("shape", "sphere"), f"{where}.shape", parameters.SHAPES),
        center=_vec(d.get("center", (0, 0, 0)), f"{where}.center"),
        radius=_num(d.get("radius", 1.0), f"{where}.radius", MIN_LENGTH, 1.0e4),
        segments=_int(d.get("segments", 256), f"{where}.segments", 3, 4096),
        rings=_int(d.get("rings", 128), f"{where}.rings", 2, 2048),
        size=_num(d.get("size", 10.0), f"{where}.size", MIN_LENGTH, 1.0e5),
    )


def _light(v: object, where: str) -> Light:
    d = _mapping(v, where)
    keys = {"name", "type", "location", "direction", "color", "spot_angle", *parameters.LIGHT}
    _known(d, keys, where)
    name = _name(d.get("name"), f"{where}.name")
    direction = _vec(d.get("direction", (0, 0, -1)), f"{where}.direction")
    if math.hypot(*direction) < 1e-9:
        raise SceneError(f"{where}.direction = {list(direction)} has zero length; a direction needs a length > 0")
    return Light(
        name=name,
        type=_choice(d.get("type", "point"), f"{where}.type", parameters.LIGHT_TYPES),
        location=_vec(d.get("location", (0, 0, 0)), f"{where}.location"),
        direction=direction,
        color=_vec(d.get("color", (1, 1, 1)), f"{where}.color", parameters.LIGHT_INTENSITY),
        spot_angle=_num(
            d.get("spot_angle", parameters.SPOT_ANGLE.default),
            f"{where}.spot_angle",
            parameters.SPOT_ANGLE.min,
            parameters.SPOT_ANGLE.max,
        ),
        **{k: _param(d, parameters.LIGHT, k, where) for k in parameters.LIGHT},
    )


def _camera(v: object, where: str) -> Camera:
    d = _mapping(v, where)
    _known(d, {"matrix_world", "type", "fov_x", "ortho_scale", "resolution", "clip_start"}, where)
    rows = _list(d.get("matrix_world"), f"{where}.matrix_world")
    if len(rows) != 4:
        raise SceneError(f"{where}.matrix_world: expected 4 rows, got {len(rows)}")
    matrix = tuple(_vec(r, f"{where}.matrix_world[{i}]", n=4) for i, r in enumerate(rows))
    _placement(matrix, f"{where}.matrix_world")
    res = _list(d.get("resolution", (512, 256)), f"{where}.resolution")
    if len(res) != 2:
        raise SceneError(f"{where}.resolution: expected [width, height], got {_show(res)}")
    return Camera(
        matrix_world=matrix,
        type=_choice(d.get("type", "PERSP"), f"{where}.type", ("PERSP", "ORTHO")),
        fov_x=_num(d.get("fov_x", Camera.fov_x), f"{where}.fov_x", 1e-3, math.pi - 1e-3),
        ortho_scale=_num(d.get("ortho_scale", 8.0), f"{where}.ortho_scale", 1e-3, 1e6),
        resolution=(_int(res[0], f"{where}.resolution[0]", 1, 8192), _int(res[1], f"{where}.resolution[1]", 1, 8192)),
        clip_start=_num(d.get("clip_start", 0.1), f"{where}.clip_start", 1e-6, 1e3),
    )


def _placement(m: tuple[tuple[float, ...], ...], where: str) -> None:
    """A camera's matrix_world: a rotation times a scale per axis, then a translation, as Blender's are.
    Anything else (a zero or singular 3 x 3 part, a shear, a projective last row) has no view to render."""
    if m[3] != (0.0, 0.0, 0.0, 1.0):
        raise SceneError(f"{where}[3] = {list(m[3])}: the last row of a placement is [0, 0, 0, 1]")
    axes = [(m[0][c], m[1][c], m[2][c]) for c in range(3)]
    lengths = [math.hypot(*a) for a in axes]
    for c, length in enumerate(lengths):
        if length < 1e-6:
            raise SceneError(
                f"{where}: column {c} (the camera's {'xyz'[c]} axis) has length {length:.3g}; at least 1e-6"
            )
    for a, b in ((0, 1), (0, 2), (1, 2)):
        cos = sum(x * y for x, y in zip(axes[a], axes[b], strict=True)) / (lengths[a] * lengths[b])
        if abs(cos) > 1e-4:
            raise SceneError(
                f"{where}: the camera's {'xyz'[a]} and {'xyz'[b]} axes (columns {a}, {b}) are not perpendicular "
                f"(cosine {cos:.3g}); the 3 x 3 part must be a rotation times a scale"
            )


def _fog(v: object, where: str) -> Fog:
    d = _mapping(v, where)
    _known(d, {"enabled", *parameters.FOG, "color"}, where)
    return Fog(
        enabled=_bool(d.get("enabled", False), f"{where}.enabled"),
        color=_vec(d.get("color", parameters.FOG_COLOR.default), f"{where}.color", parameters.FOG_COLOR),
        **{k: _param(d, parameters.FOG, k, where) for k in parameters.FOG},
    )


def _options(v: object, where: str) -> Options:
    d = _mapping(v, where)
    _known(d, {*parameters.TERMS, "saturation"}, where)
    terms = {t: _bool(d.get(t, getattr(Options, t)), f"{where}.{t}") for t in parameters.TERMS}
    return Options(
        saturation=_choice(d.get("saturation", "clamp"), f"{where}.saturation", parameters.SATURATION), **terms
    )


def read_file(path) -> bytes:
    """A scene file's bytes, read within bounds: a regular file (not a device such as /dev/zero, a FIFO, which
    would wait for a writer, or a folder) of at most MAX_FILE_BYTES, reading no more than one byte past that;
    OSError if it cannot be read, SceneError otherwise."""
    if not stat.S_ISREG(os.stat(path).st_mode):
        raise SceneError("not a regular file")
    with open(path, "rb") as f:
        data = f.read(MAX_FILE_BYTES + 1)
    if len(data) > MAX_FILE_BYTES:
        raise SceneError(f"larger than {MAX_FILE_BYTES} bytes, the most a scene file may hold")
    return data
