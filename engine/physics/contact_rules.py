"""Each contact's solver inputs from the narrow phase's arrays, compiled (numba, cached):
the pair's friction (the geometric mean of the two bodies', Colliders.pair_friction),
its restitution (the larger), the restitution threshold (engine.physics.restitution.
thresholds) and the push-out speed (engine.physics.contact_tuning.push_speed), by those
rules and in their operations' order, so the answers are theirs bit for bit. One call a
sub-step instead of a dozen numpy calls: the iterative islands' inputs (`iterative`)
and a ragdoll's island (engine.physics.coupled_kernel.picked) both use `speeds` and
`pairs`. `tune`: BOUNCE_SPEED, SLOP, BETA, PUSH_SPEED (contact_tuning), in that order.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def speeds(depth, h, tune, cap):
    """Per row of `depth` (m): the normal speed below which it bounces (negative:
    approaching) and the push-out's speed, at most `cap` (contacts PUSH_SPEED, limits
    none: np.inf)."""
    bounce_speed, slop, beta = tune[0], tune[1], tune[2]
    fast, bias = np.empty(len(depth)), np.empty(len(depth))
    for c in range(len(depth)):
        d = depth[c]
        fast[c] = -max(bounce_speed, max(-d, 0.0) / h)
        bias[c] = min(beta * (d - slop) / h if d > slop else 0.0, cap)
    return fast, bias


@njit(cache=True)
def pairs(a, b, mu_body, friction, rest):
    """Per contact (bodies a, b; b < 0 the world): its friction, sqrt(mu_a mu_b) (the
    world's `friction` for b), and its restitution, the larger of the two (the world's 0)."""
    mu, e = np.empty(len(a)), np.empty(len(a))
    for c in range(len(a)):
        other = friction if b[c] < 0 else mu_body[b[c]]
        mu[c] = np.sqrt(mu_body[a[c]] * other)
        e[c] = max(rest[a[c]], rest[b[c]] if b[c] >= 0 else 0.0)
    return mu, e


@njit(cache=True)
def iterative(skip, a, b, point, normal, depth, n, label, mu_body, friction, rest, h, tune):
    """The iterative islands' inputs (engine.physics.iterative_kernel.solve) from the
    contacts not in `skip` (M, bool; empty: none skipped, the exact islands' taken):
    bodies ia, ib (the world as body n), their points, normals and depths, each
    contact's island label[a], friction, restitution, threshold and push-out speed, and
    the bodies the contacts touch (sorted)."""
    sel = np.flatnonzero(~skip) if len(skip) else np.arange(len(a))
    m = len(sel)
    ia, ib, lab = np.empty(m, dtype=np.int64), np.empty(m, dtype=np.int64), np.empty(m, dtype=np.int64)
    sa, sb = a[sel], b[sel]
    mark = np.zeros(n, dtype=np.bool_)
    for c in range(m):
        ia[c], ib[c], lab[c] = sa[c], sb[c] if sb[c] >= 0 else n, label[sa[c]]
        mark[sa[c]] = True
        if sb[c] >= 0:
            mark[sb[c]] = True
    d = depth[sel]
    mu, e = pairs(sa, sb, mu_body, friction, rest)
    fast, bias = speeds(d, h, tune, tune[3])
    return ia, ib, point[sel], normal[sel], d, lab, mu, e, fast, bias, np.flatnonzero(mark)
