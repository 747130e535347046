"""What each ready-made sheet shows: its rows (scene descriptions) and columns (renderers). No bpy.

- `slide_deck`: one row per slide preset.
- `term_breakdown`: one scene with the model's terms switched on one at a time (ambient, + diffuse,
  + specular, + attenuation, + fog), so a difference column isolates what another renderer adds.
- `sweep`: one preset with a material parameter set to each of several values on every material.
- `renderer_pair`: one row per slide preset that two renderers can both render (the others named in the
  footer with the reason), each row saying whether the two compute the same expectation: for each term,
  whether each renderer's BSDF is the model's BRDF or an approximation of it (`Engine`).
- `model_sheet`: one preset with every sphere's specular model set to each model of the ladder in turn
  (reflection.ladder: the models by the rungs they declare) at the width the closed-form maps
  give (core/reflection/translate.py): one column per model, one row per renderer, a difference column
  for each consecutive pair, a row of lobe plots and a row of BRDF slices (core/slices.py).

A sheet's columns are renderers (each row one scene), or, where a plan has `headers`, scenes (each row
one renderer, `Row.scenes` one scene per column). Every sheet compares each column after the first
against the first, unless its `pairs` say which columns to compare.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

import numpy as np

from ..core import parameters, presets, reference, reflection, slices
from ..core.camera import view_vectors
from ..core.illumination import light_vector
from ..core.lobes import Lobe, matched_params
from ..core.scene import Scene, with_setting
from ..renderers.registry import RENDERERS, mitsuba_missing, stated_options
from . import layout


@dataclass(frozen=True)
class Column:
    renderer: str
    options: tuple[tuple[str, int], ...] = ()  # keyword options for Renderer.run, e.g. (("spp", 64),)

    @property
    def label(self) -> str:
        return " ".join([self.renderer, *(f"{k}={v}" for k, v in self.options)])


@dataclass
class Row:
    id: str  # safe in a file name: renders are saved as <id>-<renderer>.exr
    title: str  # printed left of the row
    preset: str  # the preset the row's scene comes from
    label: str  # first label line of each cell: which scene, e.g. "T4 phong-n"
    varying: str  # last label line: what this row changes
    scene: Scene
    scenes: tuple[Scene, ...] = ()  # one per column, where the plan's columns are scenes (its `headers`)
    column: Column | None = None  # then the row's one renderer
    expectation: str = ""  # the renderers sheet: whether its two renderers compute the same image, and why


@dataclass(frozen=True)
class Picture:
    """A picture cell: the lobe plot (core/lobes.py) of these lobes at one shading point."""

    title: str
    lobes: tuple[Lobe, ...]
    N: tuple[float, float, float]
    L: tuple[float, float, float]
    V: tuple[float, float, float]


@dataclass(frozen=True)
class SlicePicture:
    """A slice cell: the image slice (core/slices.py) of a lobe's f, or with `minus` the signed difference of
    two lobes' f. Drawn with numpy alone, so it needs no matplotlib (unlike a lobe plot)."""

    title: str
    lobe: Lobe
    minus: Lobe | None = None

    def cell(self, size: tuple[int, int]) -> layout.Cell:
        """The cell at a render's size (W, H): the slice, its colour bar, the scale in its notes."""
        s = slices.image_slice(self.lobe, min(size[1], 256))
        if self.minus is not None:
            s = slices.difference(s, slices.image_slice(self.minus, min(size[1], 256)))
        signed = self.minus is not None
        _, th, td = s.peak
        notes = [slices.scale_text(slices.scale_of(s), signed), f"peak at th {th:.1f}, td {td:.1f} deg"]
        return layout.Cell(["slice", self.title], picture=slices.picture(s, size, signed), notes=notes)


@dataclass
class Plan:
    name: str  # output file stem
    title: str
    rows: list[Row]
    columns: list[Column]  # the renderers: one per column, or, with `headers`, one per row
    notes: list[str] = field(default_factory=list)  # how the rows were derived, printed in the footer
    headers: tuple[str, ...] = ()  # the columns' titles where the columns are scenes
    pairs: tuple[tuple[int, int], ...] = ()  # the difference columns |a - b|; default (0, c) for each c
    pictures: tuple[Picture, ...] = ()  # a row of pictures under the renders: one per column, then per pair
    slices: tuple[SlicePicture, ...] = ()  # a row of slices under those: one per column, then per pair

    @property
    def width(self) -> int:
        """Render columns per row."""
        return len(self.headers) or len(self.columns)

    def cell(self, r: int, c: int) -> tuple[Scene, Column, str]:
        """What cell (r, c) renders, with what, and its column's title."""
        row = self.rows[r]
        if self.headers:
            return row.scenes[c], stated_target(row.column, row.preset), self.headers[c]
        return row.scene, stated_target(self.columns[c], row.preset), self.columns[c].label

    def stem(self, r: int, c: int) -> str:
        """The file stem of cell (r, c)'s render: <row>-<renderer>[-<options>], or, where the columns are
        scenes, <row>-<column's title> (the row's id names its renderer)."""
        _, column, header = self.cell(r, c)
        if self.headers:
            return f"{self.rows[r].id}-{re.sub(r'[^A-Za-z0-9.]+', '_', header)}"
        return "-".join([self.rows[r].id, column.renderer, *(f"{k}{v}" for k, v in column.options)])

    def differences(self) -> tuple[tuple[int, int], ...]:
        return self.pairs or tuple((0, c) for c in range(1, self.width))


def stated_target(column: Column, preset: str) -> Column:
    """`column` as it renders `preset`'s scenes (registry.stated_options), the target named in the cell's file."""
    return Column(column.renderer, tuple(stated_options(column.renderer, dict(column.options), preset).items()))


def default_renderers(sheet: str, available) -> list[str]:
    """The columns each sheet shows by default, given the registered renderer names."""
    cycles = ["cycles"] if "cycles" in available else []
    if sheet == "terms":
        return ["nodes", *(cycles or ["reference"])]
    if sheet == "slides":
        return ["nodes", "reference", *cycles]
    if sheet == "renderers":  # Cycles against Mitsuba's path tracer, or a one-line refusal (ValueError)
        if "mitsuba" not in available:
            raise ValueError("the default pair cycles,mitsuba needs the renderer `mitsuba` (not registered)")
        if mitsuba_missing():
            raise ValueError(f"the renderers sheet's default pair cycles,mitsuba: {mitsuba_missing()}")
        return ["cycles", "mitsuba"]
    return ["nodes", "reference"]


def slide_deck(names: list[str], resolution, columns: list[Column]) -> Plan:
    rows = []
    for name in names:
        p = presets.get(name)
        rows.append(Row(name, p.slide, name, f"{p.slide} {name}", p.title, p.scene(resolution)))
    return Plan("slides", "Illumination Lab: the slides' examples, renderer by renderer", rows, columns)


TERM_STEPS = ("ambient", "+ diffuse", "+ specular", "+ attenuation", "+ fog")


def term_breakdown(name: str, resolution, columns: list[Column]) -> Plan:
    """The preset's scene with ambient only, then each term added in turn (the preset's fog, once on).

    A light whose constants make f_at = 1 everywhere (c1 <= 1, c2 = c3 = 0) would make the attenuation
    step show nothing, so from that step on such lights take F1's constants, and the footer says so.
    """
    p = presets.get(name)
    f1 = presets.ATTENUATION_LIGHT
    rows, notes = [], []
    for k, step in enumerate(TERM_STEPS):
        desc = p.scene(resolution)
        o = desc.options
        o.ambient, o.diffuse, o.specular, o.attenuation = True, k >= 1, k >= 2, k >= 3
        desc.fog.enabled = k >= 4
        varying = step
        if k >= 3:
            trivial = [li for li in desc.lights if li.c1 <= 1.0 and li.c2 == 0.0 and li.c3 == 0.0]
            for li in trivial:
                li.c1, li.c2, li.c3 = f1.c1, f1.c2, f1.c3
            if trivial:
                varying = f"{step} (c = {f1.c1:g}, {f1.c2:g}, {f1.c3:g})"
                note = f"From '+ attenuation' on, the lights take F1's constants c = {f1.c1:g}, {f1.c2:g}, {f1.c3:g}."
                notes = [note]
        rows.append(Row(f"terms-{name}-{k + 1}", step, name, f"{p.slide} {name}", varying, desc))
    return Plan(f"terms-{name}", f"Illumination Lab: {p.slide} {name}, term by term", rows, columns, notes)


def material_parameters() -> dict:
    """What a sweep may set on a material: the slides' coefficients and every reflection model's parameters."""
    return {**parameters.MATERIAL, **reflection.every_param()}


def parse_sweep(text: str) -> tuple[str, list]:
    """'n=1,5,20' -> ('n', [1.0, 5.0, 20.0]); a colour takes 'r:g:b' or one grey level; 'specular=phong,ggx'
    (or diffuse=...) sweeps the term's reflection model. Raises ValueError."""
    key, sep, values = text.partition("=")
    key = key.strip()
    if not sep or not values.strip():
        raise ValueError(f"--sweep {text!r}: expected KEY=V1,V2,... such as n=1,5,20,40,200")
    if key in reflection.TERMS:
        names = [v.strip() for v in values.split(",")]
        known = reflection.of_term(key)
        unknown = [v for v in names if v not in known]
        if unknown:
            raise ValueError(f"--sweep {text!r}: {unknown} are not {key} models; known: {', '.join(known)}")
        return key, names
    known = material_parameters()
    if key not in known:
        raise ValueError(f"--sweep {text!r}: unknown material parameter {key!r}; known: {', '.join(known)}")
    size = known[key].size
    out = []
    for item in values.split(","):
        try:
            numbers = [float(x) for x in item.split(":")]
        except ValueError:
            raise ValueError(f"--sweep {text!r}: {item!r} is not a number") from None
        if size == 1 and len(numbers) == 1:
            out.append(numbers[0])
        elif size > 1 and len(numbers) in (1, size):
            out.append(tuple(numbers * size if len(numbers) == 1 else numbers))
        else:
            raise ValueError(f"--sweep {text!r}: {key} takes {size} number(s) per value, got {item!r}")
    return key, out


def _show(value) -> str:
    if isinstance(value, str):
        return value
    return ":".join(f"{x:g}" for x in value) if isinstance(value, tuple) else f"{value:g}"


def sweep(name: str, key: str, values: list, resolution, columns: list[Column]) -> Plan:
    """One row per value of material parameter `key`, set on every material. Raises SceneError for a value
    out of the parameter's range."""
    p = presets.get(name)
    rows = []
    for value in values:
        desc = with_setting(p.scene(resolution), "*", key, value)  # the gate names a value out of range
        shown = _show(value)
        slug = re.sub(r"[^A-Za-z0-9.]+", "_", shown)
        label = f"{key} = {shown}"
        rows.append(Row(f"{name}-{key}-{slug}", label, name, f"{p.slide} {name}", label, desc))
    label = f"{key} model" if key in reflection.TERMS else material_parameters()[key].label
    notes = [f"Every material of {name} takes {key} ({label}) from its row."]
    return Plan(f"sweep-{name}-{key}", f"Illumination Lab: {p.slide} {name}, {label} swept", rows, columns, notes)


def translated(desc: Scene, model: str) -> Scene:
    """`desc` with every material's specular model `model`, at the width the closed-form maps give for its
    own (core/lobes.py matched_params), its k_s kept."""
    d = desc.to_dict()
    for key, m in desc.materials.items():
        new = m.with_models(specular=model)
        new.params.update(matched_params(m, model))
        d["materials"][key] = new.to_dict()
    return Scene.from_dict(d)  # through the gate


def highlight(desc: Scene, index: int) -> tuple[tuple, tuple, tuple]:
    """(N, L, V) at the pixel of object `index` where R.V is largest for the first light: the shading point
    whose lobes a models sheet draws."""
    g = reference.geometry(desc)
    mask = g["index"] == index
    if not mask.any() or not desc.lights:
        raise ValueError(f"object {index} of the scene is not in view, or the scene has no light")
    P, N = g["P"][mask], g["N"][mask]
    V = view_vectors(desc.camera, P)[0]
    L = light_vector(desc.lights[0], P)[0]
    RV = np.sum((2.0 * N * np.sum(N * L, axis=-1, keepdims=True) - L) * V, axis=-1)
    k = int(np.argmax(RV))
    return tuple(map(float, N[k])), tuple(map(float, L[k])), tuple(map(float, V[k]))


def model_sheet(name: str, resolution, columns: list[Column], desc: Scene | None = None) -> Plan:
    """The ladder's models side by side on the preset's scene (or `desc`), one row per renderer in `columns`,
    the differences of consecutive models, the lobe plots at the middle sphere's highlight and the BRDF slices
    of those lobes."""
    p = presets.get(name) if desc is None else None
    desc = desc if desc is not None else p.scene(resolution)
    ladder = reflection.ladder()
    scenes = tuple(translated(desc, model) for model in ladder)
    slide = p.slide if p else "scene"
    rows = [
        Row(
            f"models-{name}-{re.sub(r'[^A-Za-z0-9.]+', '_', col.label)}",
            col.label,
            name,
            name,
            "",
            desc,
            scenes,
            col,
        )
        for col in columns
    ]
    headers = tuple(reflection.MODELS[model].width.header for model in ladder)
    pairs = tuple((c, c + 1) for c in range(len(ladder) - 1))
    middle = len(desc.objects) // 2
    N, L, V = highlight(desc, middle)

    def lobe(c: int) -> Lobe:
        m = scenes[c].materials[desc.objects[middle].material]
        return Lobe(m.specular, dict(m.params), m.ks)

    pictures = tuple(Picture(headers[c], (lobe(c),), N, L, V) for c in range(len(ladder)))
    pictures += tuple(Picture(f"{headers[a]} / {headers[b]}", (lobe(a), lobe(b)), N, L, V) for a, b in pairs)
    cuts = tuple(SlicePicture(headers[c], lobe(c)) for c in range(len(ladder)))
    cuts += tuple(SlicePicture(f"{headers[a]} - {headers[b]}", lobe(a), lobe(b)) for a, b in pairs)
    source = desc.objects[middle]
    first = desc.materials[source.material]
    key = reflection.MODELS[first.specular].width.param
    widths = ", ".join(
        f"{model} {reflection.MODELS[model].width.param} = "
        f"{reflection.closed_form(first.specular, first.params[key], model):.4g}"
        for model in ladder
    )
    notes = [
        f"Each column sets every material's specular model at the width the closed-form maps give for its own "
        f"(core/reflection/translate.py, through the Blinn exponent n'); {source.name}'s {first.specular} {key} = "
        f"{first.params[key]:.4g} gives {widths}.",
        f"Lobes: k_s pi f (N.L) in the plane of incidence at {source.name}'s highlight (the pixel of largest R.V), "
        "the light held, V dotted.",
        f"Slices: k_s f over (theta_h, theta_d) at phi_d = 90 deg (BRDF Explorer's image slice; theta_h to the "
        f"right, theta_d up, 0 to 90 deg), f on a log scale over {slices.DECADES} decades below each slice's "
        "peak; a pair's f_a - f_b signed (red: a above b), on its own scale.",
    ]
    return Plan(
        f"models-{name}",
        f"Illumination Lab: {slide} {name}, model by model",
        rows,
        list(columns),
        notes,
        headers,
        pairs,
        pictures,
        cuts,
    )


@dataclass(frozen=True)
class Engine:
    """What a renderer computes, as far as the renderers sheet says: whose BSDFs shade its terms (`bsdfs`:
    "cycles", each model's Cycles counterpart, exact or the closest lobe; "mitsuba", each model's Mitsuba
    BSDF, its own BRDF; "own", the model's formula itself), the light transport it computes (`light`), and
    whether its pixel is its centre's value (`centre`: one sample, as at spp 1) or its area's mean."""

    bsdfs: str
    light: str
    centre: bool  # with no spp or rmse given


LOCAL = "the local model (direct light, no shadows)"
S18 = "S18's recursive ray tracing"
PATHS = "path tracing (shadows, bounces)"
ENGINES = {
    "reference": Engine("own", LOCAL, True),
    "nodes": Engine("own", LOCAL, True),
    "cycles-matched": Engine("cycles", LOCAL, False),
    "mitsuba-direct": Engine("mitsuba", LOCAL, True),
    "whitted": Engine("own", S18, True),
    "cycles-whitted": Engine("cycles", S18, False),
    "cycles": Engine("cycles", PATHS, False),
    "mitsuba": Engine("mitsuba", PATHS, False),
}


def footprint(column: Column) -> str:
    """What a column's pixel is: its centre's value (one sample sits there) or its area's mean (more)."""
    options = dict(column.options)
    if "spp" in options:
        return "its centre" if options["spp"] == 1 else "its area"
    return "its centre" if ENGINES[column.renderer].centre and "rmse" not in options else "its area"


def how_rendered(renderer: str, model: reflection.ReflectionModel, params: dict, blender) -> str | None:
    """None where `renderer` shades `model`'s term at `params` with the model's own BRDF, else what it
    renders instead, on Blender `blender` ((major, minor, ...), or None: any)."""
    if ENGINES[renderer].bsdfs != "cycles":  # a model has a Mitsuba BSDF only where it is its BRDF
        return None
    c = model.counterpart
    if c.is_exact(params, blender):
        return None
    if c.twin is None:
        return c.note
    name, twin = c.twin(params)
    # A Glossy BSDF's Roughness input r is squared into the microfacet alpha (docs/conventions.md)
    shown = {"alpha": twin["roughness"] ** 2} if "roughness" in twin else twin
    return f"{name} " + ", ".join(f"{k} {v:.3g}" for k, v in shown.items())


def expectation(desc: Scene, columns: tuple[Column, Column], blender) -> tuple[bool, str]:
    """(whether the two columns compute the same expectation of `desc`, the sentence that says why): the
    same light transport over the same pixel footprint and, for every term on and each material's model
    there, both its own BRDF."""
    renderers = a, b = tuple(c.renderer for c in columns)
    if ENGINES[a].light != ENGINES[b].light:
        return False, f"differs by design: {a} computes {ENGINES[a].light}, {b} {ENGINES[b].light}"
    pixels = [footprint(c) for c in columns]
    if pixels[0] != pixels[1]:  # the same inside an object, not at its outline
        return False, f"differs by design at the outlines: {a}'s pixel is {pixels[0]}, {b}'s {pixels[1]}"
    terms = {}  # model -> the distinct parameters of the materials using it on a term that is on
    for ob in desc.objects:
        m = desc.materials[ob.material]
        for term in reflection.TERMS:
            if getattr(desc.options, term):
                model = reflection.MODELS[getattr(m, term)]
                kept = terms.setdefault(model.name, [])
                params = {q.key: m.params[q.key] for q in model.params}
                if params not in kept:
                    kept.append(params)
    approximated = []
    for name, kinds in terms.items():
        model = reflection.MODELS[name]
        said = {r: [how_rendered(r, model, params, blender) for params in kinds] for r in renderers}
        if all(x is None for r in renderers for x in said[r]):
            continue
        values = "; ".join(", ".join(f"{k} {v:.4g}" for k, v in params.items()) for params in kinds)
        parts = [
            f"{r} renders it exactly"
            if all(x is None for x in said[r])
            else f"{r} approximates it by {'; '.join(x or 'itself' for x in said[r])}"
            for r in renderers
        ]
        approximated.append(f"{name}{f' ({values})' if values else ''}: {', '.join(parts)}")
    if approximated:
        return False, "differs by design: " + ". ".join(approximated)
    split = split_closures(desc, renderers, terms)
    if split:
        return False, f"differs by design: the occluded ambient after a {split} bounce ({AMBIENT_RULE})"
    return True, "same BRDF: differences are noise"


# docs/mitsuba.md, "How close": Cycles picks one of the closures by its own sample weights
AMBIENT_RULE = "cycles hides it from its diffuse closure's rays, mitsuba's one BSDF calls every ray glossy"


def split_closures(desc: Scene, renderers, terms: dict) -> str | None:
    """The model on a term that is on whose Cycles counterpart sends rays of more than one kind (its closures),
    where path tracing shows the occluded ambient (seen by every ray but a diffuse one) and one of the two
    renders Cycles' closures and the other a Mitsuba BSDF; else None."""
    kinds = {ENGINES[r].bsdfs for r in renderers}
    glowing = desc.options.ambient and max(desc.ambient) > 0 and any(m.ka > 0 for m in desc.materials.values())
    if kinds != {"cycles", "mitsuba"} or ENGINES[renderers[0]].light != PATHS or not glowing:
        return None
    return next((name for name in terms if len(reflection.MODELS[name].counterpart.scatters) > 1), None)


def renderer_pair(names: list[str], resolution, columns: list[Column], blender=None) -> Plan:
    """The presets `names` that both renderers of `columns` can render, a row each, with the difference of
    the second against the first; the rows left out, and each differing row's reason, in the footer. Raises
    ValueError for a pair other than two renderers the sheet knows (ENGINES), or no row left."""
    pair = tuple(c.renderer for c in columns)
    unknown = [r for r in pair if r not in ENGINES]
    if len(pair) != 2 or unknown:
        given = ",".join(pair) or "none"
        raise ValueError(f"the renderers sheet compares two of {', '.join(ENGINES)}; got {given}")
    rows, left_out, notes = [], [], []
    for name in names:
        p = presets.get(name)
        desc = p.scene(resolution)
        reasons = [f"{r}: {why}" for r in pair if (why := RENDERERS[r].cannot_render(desc))]
        if reasons:
            left_out.append(f"{name} ({'; '.join(reasons)})")
            continue
        same, why = expectation(desc, tuple(stated_target(c, name) for c in columns), blender)
        verdict = "same BRDF: differences are noise" if same else "differs by design"
        rows.append(Row(name, p.slide, name, f"{p.slide} {name}", verdict, desc, expectation=why))
        if not same:
            notes.append(f"{name}: {why}.")
    if not rows:
        raise ValueError(f"no preset that both {pair[0]} and {pair[1]} render: {'; '.join(left_out)}")
    if left_out:
        notes.append(f"Left out, as {' or '.join(pair)} cannot render them: {'; '.join(left_out)}.")
    title = f"Illumination Lab: {pair[1]} against {pair[0]}, each at the preset's stated RMSE"
    return Plan(f"renderers-{pair[0]}-{pair[1]}", title, rows, list(columns), notes)
