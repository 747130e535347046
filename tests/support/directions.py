"""Directions for the reflection models' tests: (N, L, V) from angles in a tilted frame, the
configurations every model is checked at, random unit directions, and directions about N = +Z."""

import math

import numpy as np

from illumination_lab.core.reflection.directions import Directions

DEG = math.pi / 180.0


def rotation(axis, angle) -> np.ndarray:
    """Rodrigues' rotation matrix."""
    k = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K


TILT = rotation((0.3, -0.8, 0.5), 0.9)  # configurations are set up around a tilted normal, not z


def directions_at(theta_i, phi_i, theta_o, phi_o, frame=TILT) -> Directions:
    """N, L, V for polar angles theta and azimuths phi (radians) of L and V about N."""

    def polar(t, p):
        return frame @ np.array([math.sin(t) * math.cos(p), math.sin(t) * math.sin(p), math.cos(t)])

    return Directions(frame @ np.array([0.0, 0.0, 1.0]), polar(theta_i, phi_i), polar(theta_o, phi_o))


# (theta_i, phi_i, theta_o, phi_o) in degrees: forward and backward scattering, a right angle between the
# planes, L or V along N (phi undefined there), grazing, and N.L < 0; theta_o <= 90 throughout.
CONFIGURATIONS = [
    (30, 0, 60, 0),
    (60, 10, 60, 10),
    (45, 0, 20, 180),
    (70, 0, 30, 90),
    (20, 0, 75, 130),
    (0, 0, 50, 40),
    (0, 0, 50, 200),
    (40, 30, 0, 0),
    (40, 30, 0, 250),
    (85, 0, 88, 10),
    (89.9, 5, 89.5, 0),
    (100, 0, 30, 0),
]


def random_directions(n: int = 4000, seed: int = 5) -> tuple[Directions, Directions]:
    """Random unit N, L, V, and the same with L and V swapped (for reciprocity)."""
    rng = np.random.default_rng(seed)
    unit = [v / np.linalg.norm(v, axis=-1, keepdims=True) for v in rng.normal(size=(3, n, 3))]
    return Directions(*unit), Directions(unit[0], unit[2], unit[1])


Z = np.array([0.0, 0.0, 1.0])  # the normal N of every configuration
ORIGIN, UP = (0.0, 0.0, 0.0), (0.0, 0.0, 1.0)  # a shading point at the origin, its normal +z


def direction(theta, phi=0.0):
    """The unit vector at polar angle theta from N = +Z and azimuth phi."""
    theta, phi = np.broadcast_arrays(np.asarray(theta, float), np.asarray(phi, float))
    return np.stack([np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi), np.cos(theta)], axis=-1)


def in_plane(degrees: float) -> tuple[float, float, float]:
    """The unit vector at `degrees` from N = +z in the x-z plane, towards +x when positive."""
    return tuple(float(x) for x in direction(math.radians(degrees)))
