"""Unit quaternions [x, y, z, w], batched over leading axes: product, conjugate,
rotation of vectors, matrices, axis-angle, and slerp (short path, renormalised). The
`_soa` forms take component-major arrays (4, ...), for large batches of chains or
characters where each step should be one numpy call over every component."""

from __future__ import annotations

import numpy as np

IDENTITY = np.array([0.0, 0.0, 0.0, 1.0])


# a * b == (a[..., _L_IDX] * _L_SIGN) @ b: the left-multiplication matrix of a, built by one
# gather, so a batched product is three numpy calls whatever the batch shape.
_L_IDX = np.array([[3, 2, 1, 0], [2, 3, 0, 1], [1, 0, 3, 2], [0, 1, 2, 3]])
_L_SIGN = np.array([[1.0, -1, 1, 1], [1, 1, -1, 1], [-1, 1, 1, 1], [-1, -1, -1, 1]])


def _rotation_basis() -> np.ndarray:
    """(16, 9) map from the products q_i q_j to the rotation matrix entries (unit q)."""
    c = np.zeros((4, 4, 3, 3))
    x, y, z, w = range(4)
    terms = {
        (0, 0): [(w, w, 1), (x, x, 1), (y, y, -1), (z, z, -1)],
        (0, 1): [(x, y, 2), (w, z, -2)], (0, 2): [(x, z, 2), (w, y, 2)],
        (1, 0): [(x, y, 2), (w, z, 2)],
        (1, 1): [(w, w, 1), (x, x, -1), (y, y, 1), (z, z, -1)],
        (1, 2): [(y, z, 2), (w, x, -2)], (2, 0): [(x, z, 2), (w, y, -2)],
        (2, 1): [(y, z, 2), (w, x, 2)],
        (2, 2): [(w, w, 1), (x, x, -1), (y, y, -1), (z, z, 1)],
    }
    for (a, b), items in terms.items():
        for i, j, k in items:
            c[i, j, a, b] += k
    return c.reshape(16, 9)


_R_BASIS = _rotation_basis()


_LARGE = 1024  # quaternions: from this many on, the products written out beat the gather


def mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product a*b (apply b, then a). Small batches: one gather and one matmul;
    large ones (a clip's every frame): the sixteen products written out, component-wise."""
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    if max(a.size, b.size) < 4 * _LARGE:
        return (a[..., _L_IDX] * _L_SIGN @ b[..., None])[..., 0]
    ax, ay, az, aw = np.moveaxis(a, -1, 0)
    bx, by, bz, bw = np.moveaxis(b, -1, 0)
    return np.stack([aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz], axis=-1)


def conj(q: np.ndarray) -> np.ndarray:
    """The conjugate, which is the inverse of a unit quaternion."""
    out = np.array(q, dtype=np.float64, copy=True)
    out[..., :3] *= -1.0
    return out


def normalize(q: np.ndarray) -> np.ndarray:
    q = np.asarray(q, dtype=np.float64)
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate vectors v by unit quaternions q (v' = q v q*); large batches as
    v + w t + u x t with t = 2 u x v, component-wise."""
    q = np.asarray(q, dtype=np.float64)
    v = np.asarray(v, dtype=np.float64)
    if q.size < 4 * _LARGE:
        return (to_matrix(q) @ v[..., None])[..., 0]
    x, y, z, w = np.moveaxis(q, -1, 0)
    vx, vy, vz = np.moveaxis(v, -1, 0)
    tx, ty, tz = 2 * (y * vz - z * vy), 2 * (z * vx - x * vz), 2 * (x * vy - y * vx)
    return np.stack([vx + w * tx + y * tz - z * ty, vy + w * ty + z * tx - x * tz,
                     vz + w * tz + x * ty - y * tx], axis=-1)


def about_y(angle: float) -> np.ndarray:
    """The rotation by `angle` about +y (xyzw): a heading, +z turned to (sin a, 0, cos a)."""
    return np.array([0.0, np.sin(angle / 2), 0.0, np.cos(angle / 2)])


def to_matrix(q: np.ndarray) -> np.ndarray:
    """3x3 rotation matrices from unit quaternions (one outer product and one matmul)."""
    q = np.asarray(q, dtype=np.float64)
    outer = (q[..., :, None] * q[..., None, :]).reshape(q.shape[:-1] + (16,))
    return (outer @ _R_BASIS).reshape(q.shape[:-1] + (3, 3))


def _right_table(conjugate: bool) -> np.ndarray:
    """Rows into [b; -b] giving the matrix R with a * b = R a (a * conj(b) if `conjugate`)."""
    sign = np.array([[1, 1, -1, 1], [-1, 1, 1, 1], [1, -1, 1, 1], [-1, -1, -1, 1]])
    if conjugate:
        sign = np.where(_L_IDX < 3, -sign, sign)
    return _L_IDX + np.where(sign < 0, 4, 0)


_RIGHT = {False: _right_table(False), True: _right_table(True)}


def mul_soa(a: np.ndarray, b: np.ndarray, conjugate_b: bool = False) -> np.ndarray:
    """a * b (a * conj(b) with `conjugate_b`) of component-major quaternions (4, B): one
    gather of b's signed entries into its right-multiplication matrix, one contraction."""
    signed = np.empty((8,) + b.shape[1:], dtype=b.dtype)
    signed[:4] = b
    np.negative(b, out=signed[4:])
    return np.einsum("ijb,jb->ib", signed.take(_RIGHT[conjugate_b], 0), a)


def _pair_basis() -> tuple[np.ndarray, np.ndarray, dict]:
    """The 10 distinct products q_i q_j (i <= j) and, per dtype, the (9, 10) map from them
    to the rotation matrix entries (_R_BASIS with the symmetric pairs folded)."""
    pairs = [(i, j) for i in range(4) for j in range(i, 4)]
    full = _R_BASIS.reshape(4, 4, 9)
    basis = np.array([full[i, j] + (full[j, i] if i != j else 0.0) for i, j in pairs]).T
    return (np.array([i for i, _ in pairs]), np.array([j for _, j in pairs]),
            {np.dtype(t): np.ascontiguousarray(basis, dtype=t) for t in (np.float32, np.float64)})


_PAIR_I, _PAIR_J, _PAIR_BASIS = _pair_basis()
_SMALL = 4096   # quaternions: below this, 10 products and one small matmul beat the formulas


def to_matrix_soa(q: np.ndarray) -> np.ndarray:
    """Rotation matrices (3, 3, ...) from component-major quaternions (4, ...). Small
    batches: the 10 distinct products and one (9, 10) matmul, few numpy calls; large ones:
    plain elementwise formulas, which need no temporaries of ten rows."""
    basis = _PAIR_BASIS.get(q.dtype)
    if basis is not None and q[0].size <= _SMALL:
        products = q.take(_PAIR_I, 0)
        products *= q.take(_PAIR_J, 0)
        return (basis @ products.reshape(10, -1)).reshape((3, 3) + q.shape[1:])
    x, y, z, w = q
    xx, yy, zz = x * x, y * y, z * z
    xy, xz, yz = x * y, x * z, y * z
    wx, wy, wz = w * x, w * y, w * z
    return np.array([[1 - 2 * (yy + zz), 2 * (xy - wz), 2 * (xz + wy)],
                     [2 * (xy + wz), 1 - 2 * (xx + zz), 2 * (yz - wx)],
                     [2 * (xz - wy), 2 * (yz + wx), 1 - 2 * (xx + yy)]])


# Shepperd's four cases, by the largest of (m00, m11, m22, trace): per case, which of the
# off-diagonal sums and differences (m21 - m12, m02 - m20, m10 - m01, m01 + m10, m02 + m20,
# m12 + m21) each component divides by r; the case's own component (x, y, z, w for cases
# 0..3) is r / 4 instead (its slot here is a placeholder).
_SHEPPERD = np.array([[0, 3, 4, 0], [3, 0, 5, 1], [4, 5, 0, 2], [0, 1, 2, 0]])


def from_matrix(m: np.ndarray) -> np.ndarray:
    """Unit quaternions from 3x3 rotation matrices (Shepperd's method, batched: each
    matrix's case picked by one gather, so the cost does not grow with the cases met)."""
    m = np.asarray(m, dtype=np.float64)
    shape = m.shape[:-2]
    m = m.reshape(-1, 9)
    m00, m01, m02, m10, m11, m12, m20, m21, m22 = m.T
    n = m.shape[0]
    diag = np.empty((n, 4))
    diag[:, :3] = m[:, ::4]
    diag[:, 3] = m00 + m11 + m22
    k = np.argmax(diag, axis=-1)
    t = np.empty((n, 4))
    t[:, 0] = 1.0 + m00 - m11 - m22
    t[:, 1] = 1.0 + m11 - m00 - m22
    t[:, 2] = 1.0 + m22 - m00 - m11
    t[:, 3] = 1.0 + diag[:, 3]
    rows = np.arange(n)
    r = np.sqrt(t[rows, k]) * 2
    terms = np.empty((n, 6))
    np.subtract(m21, m12, out=terms[:, 0])
    np.subtract(m02, m20, out=terms[:, 1])
    np.subtract(m10, m01, out=terms[:, 2])
    np.add(m01, m10, out=terms[:, 3])
    np.add(m02, m20, out=terms[:, 4])
    np.add(m12, m21, out=terms[:, 5])
    q = terms[rows[:, None], _SHEPPERD[k]] / r[:, None]
    q[rows, k] = 0.25 * r
    return normalize(q).reshape(shape + (4,))


def from_axis_angle(axis: np.ndarray, angle: np.ndarray | float) -> np.ndarray:
    """Rotation by `angle` radians about `axis` (normalised here)."""
    axis = np.asarray(axis, dtype=np.float64)
    axis = axis / np.linalg.norm(axis, axis=-1, keepdims=True)
    half = 0.5 * np.asarray(angle, dtype=np.float64)[..., None]
    return np.concatenate([axis * np.sin(half), np.cos(half)], axis=-1)


def slerp(a: np.ndarray, b: np.ndarray, t: np.ndarray | float) -> np.ndarray:
    """Spherical interpolation from a (t=0) to b (t=1) along the short path, renormalised;
    exact at t = 0 and t = 1, and a normalised lerp where a and b nearly coincide."""
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    t = np.asarray(t, dtype=np.float64)[..., None]
    d = np.sum(a * b, axis=-1, keepdims=True)
    sign = np.where(d < 0, -1.0, 1.0)
    d = np.minimum(d * sign, 1.0)
    theta = np.arccos(d)
    s = np.sin(theta)
    small = s < 1e-6
    inv = 1.0 / np.where(small, 1.0, s)
    wa = np.where(small, 1.0 - t, np.sin((1.0 - t) * theta) * inv)
    wb = np.where(small, t, np.sin(t * theta) * inv) * sign
    out = wa * a + wb * b
    out /= np.sqrt(np.sum(out * out, axis=-1, keepdims=True))
    out = np.where(t <= 0.0, a, out)
    return np.where(t >= 1.0, b, out)
