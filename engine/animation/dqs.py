"""Dual-quaternion skinning (Kavan, Collins, Zara and O'Sullivan 2007) on the CPU, the same
maths as shaders/skinned_dqs.vert: each joint's skin matrix becomes a unit dual quaternion
(rotation q, dual part 0.5 t q); a vertex blends its joints' dual quaternions with its
weights, each with the sign whose rotation agrees with the vertex's first influence
(q and -q are the same rotation; the loaders put the heaviest influence first), divides
by the rotation part's length, and applies the rigid motion that results. A twisting
joint keeps its volume where linear blend pinches it (the "candy wrapper").

Scale: a skin matrix with uniform scale s (world x inverse bind) is s times a rigid
motion; s is blended linearly beside the dual quaternions and applied to the bind
position first, p' = DQ(sum_k w_k s_k p), exact for a vertex whose joints share one
scale. Non-uniform scale, shear or a mirror has no dual quaternion: a palette with one
such joint is skinned by linear blend instead, and the first time for each mesh one
warning says so."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from engine.animation import skinning
from engine.animation.skinning import SkinInput
from engine.core.system import log
from engine.math import quat
from engine.math.vec import cross

METHODS = ("linear", "dqs")
RIGID_TOL = 1e-4        # |R^T R - I| above this (after dividing out the scale): not rigid
_warned: set[str] = set()


@dataclass
class DualPalette:
    """Per joint: the rotation quaternion (J, 4) [x, y, z, w], the dual part (J, 4) and
    the uniform scale (J,); `texels()` packs them for the shader's texture."""

    real: np.ndarray
    dual: np.ndarray
    scale: np.ndarray

    def rows(self, dtype=np.float64) -> np.ndarray:
        """(9, J) component-major: real x y z w, dual x y z w, scale."""
        return np.ascontiguousarray(np.concatenate([self.real.T, self.dual.T, self.scale[None]]), dtype=dtype)

    def texels(self) -> np.ndarray:
        """(J, 3, 4) float32: real, dual, (scale, 0, 0, 0) per joint."""
        extra = np.zeros((len(self.scale), 4))
        extra[:, 0] = self.scale
        return np.ascontiguousarray(np.stack([self.real, self.dual, extra], axis=1), dtype=np.float32)


def dual_palette(palette: np.ndarray) -> DualPalette | None:
    """Dual quaternions of a (J, 4, 4) skin-matrix palette, or None where a joint has
    non-uniform scale, shear or a mirror (then only linear blend applies)."""
    a = np.asarray(palette, dtype=np.float64)[:, :3, :3]
    s = np.cbrt(np.linalg.det(a))
    if np.any(s <= 1e-12):
        return None
    r = a / s[:, None, None]
    if np.abs(r.transpose(0, 2, 1) @ r - np.eye(3)).max(initial=0.0) > RIGID_TOL:
        return None
    q = quat.from_matrix(r)
    t = np.concatenate([np.asarray(palette, dtype=np.float64)[:, :3, 3], np.zeros((len(q), 1))], axis=1)
    return DualPalette(q, 0.5 * quat.mul(t, q), s)


def blend(dp: DualPalette, mesh: SkinInput) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """Per vertex, component-major: the blended rotation (3, 3, V) and translation (3, V)
    of the normalised dual quaternion, and the blended scale (V,), None where every joint
    has scale 1. The sign of joint a against joint b is one (J, J) table per palette, so
    antipodality costs one gather per influence, not a 4-component dot product."""
    rows = dp.rows(mesh.positions.dtype)
    scaled = bool(np.any(np.abs(dp.scale - 1.0) > 1e-9))
    if not scaled:
        rows = rows[:8]
    k, v = mesh.joints.shape
    n = len(dp.scale)
    g = np.take(rows, mesh.joints.reshape(-1), axis=1).reshape(len(rows), k, v)
    sign = np.where(dp.real @ dp.real.T < 0, -1.0, 1.0).astype(mesh.weights.dtype).reshape(-1)
    w = np.take(sign, mesh.joints * n + mesh.joints[0])
    w *= mesh.weights
    b = np.einsum("ckv,kv->cv", g[:8], w)
    scale = np.einsum("kv,kv->v", g[8], mesh.weights) if scaled else None
    b *= 1.0 / np.sqrt(np.maximum(np.einsum("cv,cv->v", b[:4], b[:4]), 1e-30))
    r, d = b[:4], b[4:]
    t = r[3] * d[:3]
    t -= d[3] * r[:3]
    t += cross(r[:3], d[:3], axis=0)
    t *= 2.0
    return quat.to_matrix_soa(r), t, scale


def skin_dqs(dp: DualPalette, mesh: SkinInput, out: np.ndarray, morph: np.ndarray | None = None) -> np.ndarray:
    """Positions skinned with dual quaternions, in the mesh's precision, written into
    `out` (V, 3) and returned; `morph` (V, 3) offsets added to the bind positions first."""
    rot, t, scale = blend(dp, mesh)
    pt = skinning.bind_positions(mesh, morph)
    if scale is not None:
        pt = pt * scale
    o = out.T   # (3, V), a view of the caller's array
    o[...] = t
    o += rot[:, 0] * pt[0]
    o += rot[:, 1] * pt[1]
    o += rot[:, 2] * pt[2]
    return out


def skin_normals_dqs(dp: DualPalette, mesh: SkinInput, out: np.ndarray) -> np.ndarray:
    """Normals (the mesh prepared from them in place of positions) turned by each
    vertex's blended rotation (unit length kept), written into `out` (V, 3)."""
    rot, _, _ = blend(dp, mesh)
    np.einsum("ijv,jv->vi", rot, mesh.positions, out=out)
    return out


def skin(method: str, palette: np.ndarray, mesh: SkinInput, out: np.ndarray, label: str = "mesh",
         morph: np.ndarray | None = None) -> np.ndarray:
    """Positions by `method` ('linear' or 'dqs') written into `out` (V, 3), which the
    caller owns (`skinning.output`), and returned; `morph` (V, 3) offsets are added to the
    bind positions first (`skinning.skin`). The palette and output are checked against
    the mesh once (`skinning.check`). A palette dual quaternions cannot represent is
    skinned by linear blend, with one warning per `label`."""
    if method == "dqs":
        skinning.check(palette, mesh, out)
        dp = dual_palette(palette)
        if dp is not None:
            return skin_dqs(dp, mesh, out, morph)
        warn_fallback(label)
    return skinning.skin(palette, mesh, out, morph)


def warn_fallback(label: str) -> None:
    """The one warning per mesh that its dual-quaternion skinning fell back to linear blend."""
    if label not in _warned:
        _warned.add(label)
        log.warning("%s: a joint has non-uniform scale, shear or a mirror; dual-quaternion skinning "
                    "falls back to linear blend", label)
