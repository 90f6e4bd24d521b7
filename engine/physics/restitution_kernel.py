"""The restitution rule's collision passes compiled (numba, cached): imported by
engine.physics.restitution only when a bouncy contact is there, so that module, which
every contact solve imports, stays free of numba at import."""

from __future__ import annotations

from numba import njit


@njit(cache=True)
def collision_passes(bouncy, a, b, d, ang_a, ang_b, resp_a, resp_b, eff, inv_m, e, fast, v, w):
    """Guendelman-Bridson-Fedkiw collision passes over contacts `bouncy` (see
    engine.physics.restitution): each that approaches faster than fast[c] gets
    -(1 + e) times its normal speed, until none does (at most two passes per contact)."""
    passes = 0
    for _ in range(2 * len(bouncy)):
        passes += 1
        hit = False
        for t in range(len(bouncy)):
            c = bouncy[t]
            ia, ib = a[c], b[c]
            rel = 0.0
            for k in range(3):
                rel += (v[ia, k] - v[ib, k]) * d[c, k] + w[ia, k] * ang_a[c, k] - w[ib, k] * ang_b[c, k]
            if rel < fast[c]:
                delta = -(1.0 + e[c]) * rel * eff[c]
                for k in range(3):
                    v[ia, k] += inv_m[ia] * delta * d[c, k]
                    v[ib, k] -= inv_m[ib] * delta * d[c, k]
                    w[ia, k] += delta * resp_a[c, k]
                    w[ib, k] -= delta * resp_b[c, k]
                hit = True
        if not hit:
            break
    return passes
