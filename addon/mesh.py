"""Tessellated spheres built straight from numpy arrays (far faster than bpy.ops at high resolution)."""

import bpy
import numpy as np


def uv_sphere_arrays(segments: int, rings: int, radius: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Vertices (V, 3), polygon sizes (F,) and flat loop vertex indices of a UV sphere, poles on +-Z.

    The vertices lie exactly on the sphere; with an even ring count the equator is a ring of
    vertices, so the points facing the camera axis are vertices with exact normals.
    """
    theta = np.linspace(0.0, np.pi, rings + 1)[1:-1]  # polar angle of the inner rings
    phi = np.linspace(0.0, 2.0 * np.pi, segments, endpoint=False)
    t, p = np.meshgrid(theta, phi, indexing="ij")
    ring = np.stack([np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t)], axis=-1).reshape(-1, 3)
    verts = np.vstack([(0.0, 0.0, 1.0), ring, (0.0, 0.0, -1.0)]) * radius
    south = len(verts) - 1

    s = np.arange(segments)
    s1 = (s + 1) % segments
    r = np.arange(rings - 2)[:, None]
    top = np.stack([np.zeros(segments, int), 1 + s, 1 + s1], axis=-1)
    quads = np.stack(
        [1 + r * segments + s, 1 + (r + 1) * segments + s, 1 + (r + 1) * segments + s1, 1 + r * segments + s1], axis=-1
    ).reshape(-1, 4)
    bottom = np.stack(
        [np.full(segments, south), 1 + (rings - 2) * segments + s1, 1 + (rings - 2) * segments + s], axis=-1
    )
    sizes = np.concatenate([np.full(segments, 3), np.full(len(quads), 4), np.full(segments, 3)])
    loops = np.concatenate([top.ravel(), quads.ravel(), bottom.ravel()])
    return verts, sizes, loops


def mesh_from_arrays(name: str, verts: np.ndarray, sizes: np.ndarray, loops: np.ndarray, smooth: bool = True):
    mesh = bpy.data.meshes.new(name)
    mesh.vertices.add(len(verts))
    mesh.vertices.foreach_set("co", verts.astype(np.float32).ravel())
    mesh.loops.add(len(loops))
    mesh.loops.foreach_set("vertex_index", loops.astype(np.int32))
    mesh.polygons.add(len(sizes))
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]])
    mesh.polygons.foreach_set("loop_start", starts.astype(np.int32))
    mesh.update(calc_edges=True)
    if smooth:
        mesh.shade_smooth()
    return mesh


def uv_sphere(name: str, segments: int, rings: int, radius: float = 1.0):
    return mesh_from_arrays(name, *uv_sphere_arrays(segments, rings, radius))
