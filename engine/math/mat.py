"""4x4 matrices (row-major numpy, column vectors): perspective, look-at, and the
column-major 16-number form files and OpenGL use."""

from __future__ import annotations

import math

import numpy as np


def perspective(fov_y: float, aspect: float, near: float, far: float) -> np.ndarray:
    """OpenGL projection matrix for a vertical field of view in radians."""
    f = 1.0 / math.tan(0.5 * fov_y)
    m = np.zeros((4, 4))
    m[0, 0] = f / aspect
    m[1, 1] = f
    m[2, 2] = (far + near) / (near - far)
    m[2, 3] = 2 * far * near / (near - far)
    m[3, 2] = -1.0
    return m


def look_at(eye: np.ndarray, target: np.ndarray, up=(0.0, 1.0, 0.0)) -> np.ndarray:
    """View matrix of a camera at `eye` looking at `target`."""
    eye = np.asarray(eye, dtype=np.float64)
    f = np.asarray(target, dtype=np.float64) - eye
    f /= np.linalg.norm(f)
    s = np.cross(f, up)
    n = np.linalg.norm(s)
    s = s / n if n > 1e-9 else np.array([1.0, 0.0, 0.0])
    u = np.cross(s, f)
    m = np.eye(4)
    m[0, :3], m[1, :3], m[2, :3] = s, u, -f
    m[:3, 3] = -m[:3, :3] @ eye
    return m


def to_gl(m: np.ndarray) -> tuple[float, ...]:
    """16 floats, column-major, for a GL uniform or a file."""
    return tuple(float(x) for x in np.asarray(m, dtype=np.float64).T.reshape(-1))


def from_gl(values) -> np.ndarray:
    """A row-major 4x4 from 16 column-major numbers."""
    return np.asarray(values, dtype=np.float64).reshape(4, 4).T
