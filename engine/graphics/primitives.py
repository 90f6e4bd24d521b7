"""Triangle meshes for the lit primitives, as numpy arrays (positions, normals, indices).
No OpenGL here, so tests can check the geometry directly."""

from __future__ import annotations

import numpy as np


def box(size=(1.0, 1.0, 1.0)):
    """A box centred on the origin with full extents `size`; flat normals (24 vertices)."""
    h = np.asarray(size, dtype=np.float64) / 2
    pos, nrm, idx = [], [], []
    for axis in range(3):
        for sign in (1.0, -1.0):
            n = np.zeros(3)
            n[axis] = sign
            u = np.zeros(3)
            u[(axis + 1) % 3] = 1.0
            v = np.cross(n, u)
            base = len(pos)
            for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
                pos.append((n + a * u + b * v) * h)
                nrm.append(n)
            idx += [base, base + 1, base + 2, base, base + 2, base + 3]
    return np.array(pos), np.array(nrm), np.array(idx, dtype=np.uint32)


def sphere(radius=0.5, rings=16, segments=32, y_offset=0.0, hemisphere=0):
    """A UV sphere; `hemisphere` +1 or -1 keeps only the upper or lower half (for capsules),
    shifted by `y_offset`."""
    lat_lo, lat_hi = -np.pi / 2, np.pi / 2
    if hemisphere > 0:
        lat_lo = 0.0
    elif hemisphere < 0:
        lat_hi = 0.0
    lat = np.linspace(lat_lo, lat_hi, rings + 1)
    lon = np.linspace(0.0, 2 * np.pi, segments + 1)
    la, lo = np.meshgrid(lat, lon, indexing="ij")
    n = np.stack([np.cos(la) * np.sin(lo), np.sin(la), np.cos(la) * np.cos(lo)], axis=-1)
    n = n.reshape(-1, 3)
    p = n * radius + np.array([0.0, y_offset, 0.0])
    return p, n, grid_indices(rings, segments)


def grid_indices(rows: int, cols: int) -> np.ndarray:
    """Two counter-clockwise triangles per cell of a (rows+1) x (cols+1) vertex grid."""
    r, c = np.meshgrid(np.arange(rows), np.arange(cols), indexing="ij")
    a = r * (cols + 1) + c
    b = a + cols + 1
    tris = np.stack([a, a + 1, b + 1, a, b + 1, b], axis=-1)
    return tris.reshape(-1).astype(np.uint32)


def capsule(radius=0.25, height=1.0, rings=8, segments=32):
    """A capsule along +Y: two hemispheres `height` apart joined by a cylinder."""
    top = sphere(radius, rings, segments, height / 2, +1)
    bottom = sphere(radius, rings, segments, -height / 2, -1)
    lon = np.linspace(0.0, 2 * np.pi, segments + 1)
    ring = np.stack([np.sin(lon), np.zeros_like(lon), np.cos(lon)], axis=-1)
    cyl_n = np.concatenate([ring, ring])
    cyl_p = cyl_n * radius
    cyl_p[: segments + 1, 1] = -height / 2
    cyl_p[segments + 1:, 1] = height / 2
    parts = [bottom, (cyl_p, cyl_n, grid_indices(1, segments)), top]
    return merge(parts)


def merge(parts):
    """Concatenate (positions, normals, indices) meshes into one."""
    pos, nrm, idx, base = [], [], [], 0
    for p, n, i in parts:
        pos.append(p)
        nrm.append(n)
        idx.append(i + base)
        base += len(p)
    return np.concatenate(pos), np.concatenate(nrm), np.concatenate(idx).astype(np.uint32)


def floor_grid(size: float = 20.0, step: float = 0.5):
    """Line-segment endpoints and colours of the floor grid on y = 0: fine lines every
    `step`, darker lines every metre, and the X (red) and Z (blue) axes."""
    half = size / 2
    n = int(round(half / step))
    ticks = np.arange(-n, n + 1) * step
    pos, col = [], []
    for t in ticks:
        major = abs(t - round(t)) < 1e-9
        if abs(t) < 1e-9:
            cx, cz = (0.75, 0.2, 0.2), (0.2, 0.3, 0.8)
        else:
            cx = cz = (0.30, 0.32, 0.36) if major else (0.45, 0.47, 0.50)
        pos += [(-half, 0, t), (half, 0, t), (t, 0, -half), (t, 0, half)]
        col += [cx, cx, cz, cz]
    return np.array(pos), np.array(col)
