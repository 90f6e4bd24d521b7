"""The restitution rule's collision passes compiled (numba, cached): imported by
engine.physics.restitution only when a bouncy contact is there, so that module, which
every contact solve imports, stays free of numba at import. A contact's normal row is
read and moved with the sweeps' own row helpers (engine.physics.row_sweep)."""

from __future__ import annotations

from numba import njit

from engine.physics.row_sweep import move, speed


@njit(cache=True)
def collision_passes(bouncy, body, jac, wjt, eff, e, fast, u):
    """Guendelman-Bridson-Fedkiw collision passes over contacts `bouncy` (see
    engine.physics.restitution): each whose normal row 3 c approaches faster than
    fast[c] gets -(1 + e) times its normal speed, until none does (at most two passes
    per contact)."""
    passes = 0
    for _ in range(2 * len(bouncy)):
        passes += 1
        hit = False
        for t in range(len(bouncy)):
            c = bouncy[t]
            rel = speed(body, jac, u, 3 * c)
            if rel < fast[c]:
                move(body, wjt, u, 3 * c, -(1.0 + e[c]) * rel * eff[c])
                hit = True
        if not hit:
            break
    return passes
