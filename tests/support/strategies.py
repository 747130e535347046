"""The Hypothesis strategies that draw slide materials, lights, fog, switches, cameras and whole scene
descriptions."""

import math

import numpy as np
from hypothesis import strategies as st

from illumination_lab.core.scene import Camera, Fog, Light, Material, Object, Options, Scene

unit = st.floats(0.0, 1.0)
colour = st.tuples(unit, unit, unit)


def material_strategy(n_max: float, checkers: tuple[float, ...]):
    """Random slide materials: every coefficient in [0, 1], n up to `n_max`, a checker frequency of `checkers`."""
    return st.builds(
        Material,
        ka=unit,
        kd=unit,
        ks=unit,
        n=st.floats(0.0, n_max),
        Od=colour,
        Os=colour,
        ki=unit,
        checker=st.sampled_from(checkers),
        Od2=colour,
    )


materials = material_strategy(60.0, (0.0, 0.0, 0.7))
lights = st.builds(
    Light,
    name=st.just("L"),
    type=st.sampled_from(["point", "spot", "directional"]),
    location=st.tuples(st.floats(-4, 4), st.floats(-6, -1), st.floats(-3, 4)),
    direction=st.tuples(st.floats(-1, 1), st.floats(0.2, 1), st.floats(-1, 0.3)),
    color=st.tuples(*[st.floats(0.0, 2.0)] * 3),
    c1=st.floats(0.0, 2.0),
    c2=st.floats(0.0, 1.0),
    c3=st.floats(0.0, 0.5),
    spot_angle=st.floats(0.05, 1.5),
    spot_exponent=st.floats(0.0, 20.0),
)
fogs = st.builds(
    lambda on, za, span, sa, sb, c: Fog(enabled=on, z_a=za, z_b=za + span, s_a=sa, s_b=sb, color=c),
    st.booleans(),
    st.floats(0.0, 12.0),
    st.floats(0.0, 10.0),
    unit,
    unit,
    colour,
)


def options_with(saturations=("clamp", "normalize", "none")):
    return st.builds(
        Options,
        **{t: st.booleans() for t in ("intrinsic", "ambient", "diffuse", "specular", "attenuation")},
        saturation=st.sampled_from(saturations),
    )


options = options_with(("clamp", "none"))  # what the passes can check: normalise divides by the image's maximum
coordinate = st.floats(-50.0, 50.0)
position = st.tuples(coordinate, coordinate, coordinate)


def rigid(angles, location) -> tuple[tuple[float, ...], ...]:
    """A camera's matrix_world: the XYZ Euler rotation `angles`, then the translation `location`."""
    (cx, cy, cz), (sx, sy, sz) = np.cos(angles), np.sin(angles)
    rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    m = np.eye(4)
    m[:3, :3], m[:3, 3] = rz @ ry @ rx, location
    return tuple(tuple(float(x) for x in row) for row in m)


angle = st.floats(-math.pi, math.pi)
cameras = st.builds(
    lambda kind, angles, location, fov_x, ortho_scale, resolution, clip_start: Camera(
        rigid(angles, location), kind, fov_x, ortho_scale, resolution, clip_start
    ),
    st.sampled_from(["PERSP", "ORTHO"]),
    st.tuples(angle, angle, angle),
    position,
    st.floats(1e-3, math.pi - 1e-3),  # the gate's range
    st.floats(1e-3, 1e3),
    st.tuples(st.integers(4, 64), st.integers(4, 64)),  # Blender's smallest resolution is 4; the gate allows 1
    st.floats(1e-6, 10.0),
)


@st.composite
def descriptions(draw):
    """Any scene the gate accepts and Blender can hold: cameras of both kinds anywhere, spheres, meshes
    of every shading and planes, every light type, fog, every switch and saturation mode."""
    objects, mats = [], {}
    for i in range(draw(st.integers(0, 3))):
        shape = draw(st.sampled_from(["sphere", "mesh", "plane"]))
        m = draw(materials)
        mats[f"m{i}"] = Material(
            **{
                **m.__dict__,
                "n": draw(st.floats(0.0, 1e6)),
                "kr": draw(unit),
                "kt": draw(unit),
                "ior": draw(st.floats(1.0, 3.0)),
                "shading": draw(st.sampled_from(["per-pixel", "gouraud", "flat"])) if shape == "mesh" else "per-pixel",
            }
        )
        objects.append(
            Object(
                name=f"S{i}",
                material=f"m{i}",
                shape=shape,
                center=draw(position),
                radius=draw(st.floats(1e-4, 1e4)),
                segments=draw(st.integers(3, 16)),
                rings=draw(st.integers(2, 8)),
                size=draw(st.floats(1e-4, 1e5)),
            )
        )
    lit = draw(st.lists(lights, max_size=3))
    lit = [
        Light(
            **{
                **li.__dict__,
                "name": f"L{i}",
                "location": draw(position),
                "direction": draw(position.filter(lambda v: math.hypot(*v) > 1e-3)),
                "color": draw(st.tuples(*[st.floats(0.0, 1e4)] * 3)),
                # Blender's smallest spot is 1 degree (its spot_size), gamma 0.5 degrees; the gate allows 0.
                "spot_angle": draw(st.floats(0.01, math.pi / 2)),
            }
        )
        for i, li in enumerate(lit)
    ]
    return Scene(
        camera=draw(cameras),
        objects=objects,
        materials=mats,
        lights=lit,
        ambient=draw(st.tuples(*[st.floats(0.0, 1e4)] * 3)),
        fog=draw(fogs),
        options=draw(options_with()),
    )
