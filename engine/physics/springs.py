"""Damped springs between anchor points of two bodies (or a body and a world point):
forces, not constraints. Along the line between the anchors, F = -k (|d| - L) - c
(relative anchor speed along d), applied at each anchor (so it turns the bodies too)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from engine.math import quat
from engine.math.vec import cross
from engine.physics.bodies import pad_zero, padded


@dataclass
class Springs:
    a: np.ndarray          # (S,) body a
    b: np.ndarray          # (S,) body b, -1 the world
    ra: np.ndarray         # (S, 3) anchor in a's frame
    rb: np.ndarray         # (S, 3) anchor in b's frame, or the world point
    length: np.ndarray     # (S,) rest length, m
    stiffness: np.ndarray  # (S,) N/m
    damping: np.ndarray    # (S,) N s/m

    def __len__(self) -> int:
        return len(self.a)


def ends(s: Springs, x: np.ndarray, q: np.ndarray):
    """World anchor points and lever arms of both ends (a world end is its point)."""
    xp, qp = padded(x, q)
    la, lb = quat.rotate(qp[s.a], s.ra), quat.rotate(qp[s.b], s.rb)
    return xp[s.a] + la, la, xp[s.b] + lb, lb


def stretch(s: Springs, x: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Each spring's length minus its rest length (m): its energy is k stretch^2 / 2."""
    pa, _, pb, _ = ends(s, x, q)
    d = pa - pb
    return np.sqrt(np.einsum("ij,ij->i", d, d)) - s.length


def forces(s: Springs, x: np.ndarray, q: np.ndarray, v: np.ndarray, w: np.ndarray):
    """Each body's spring force and torque, (N, 3) each."""
    n = len(x)
    pa, la, pb, lb = ends(s, x, q)
    vp, wp = pad_zero(v), pad_zero(w)
    d = pa - pb
    length = np.sqrt(np.einsum("ij,ij->i", d, d))
    u = d / np.maximum(length, 1e-12)[:, None]
    rel = vp[s.a] + cross(wp[s.a], la) - vp[s.b] - cross(wp[s.b], lb)
    mag = -s.stiffness * (length - s.length) - s.damping * np.einsum("ij,ij->i", rel, u)
    fa = u * mag[:, None]
    f, tau = np.zeros((n + 1, 3)), np.zeros((n + 1, 3))
    np.add.at(f, s.a, fa)
    np.add.at(f, s.b, -fa)
    np.add.at(tau, s.a, cross(la, fa))
    np.add.at(tau, s.b, -cross(lb, fa))
    return f[:n], tau[:n]
