"""Which islands the iterative solve left unsettled are towers to solve directly instead
(engine.physics.contacts' iterative islands stage): a tall stack's load climbs too slowly
through Gauss-Seidel's passes, where a pile converges well enough and its direct solve
would cost more."""

from __future__ import annotations

import numpy as np

from engine.physics.collide import Contacts

EXACT_CONTACTS = 200  # contacts at most in an island solved directly instead ...
REDO = 2              # ... at most this many islands a step ...
TOWER = 5             # ... and only towers: at least this many bodies per body resting on the ground


def unsettled(con: Contacts, order: np.ndarray, starts: np.ndarray, done: np.ndarray, speed: np.ndarray,
              resting: float) -> list[np.ndarray]:
    """Islands (`order`'s contacts from `starts`) the iterations did not settle (`done`)
    that are at rest (every contact's bodies slower than `resting`: `speed` per contact),
    have at most EXACT_CONTACTS contacts and stand on few bodies (TOWER bodies or more per
    body on the floor or on something fixed): their contacts' masks, at most REDO."""
    out = []
    for k in np.flatnonzero(~done).tolist():
        if len(out) == REDO:
            break
        lo, hi = starts[k], starts[k + 1]
        mine = order[lo:hi]
        if hi - lo > EXACT_CONTACTS or speed[mine].max() >= resting:
            continue
        bodies = np.unique(np.concatenate([con.a[mine], con.b[mine]]))
        grounded = np.unique(con.a[mine][~np.isin(con.b[mine], bodies[bodies >= 0]) | (con.b[mine] < 0)])
        if len(bodies[bodies >= 0]) >= TOWER * len(grounded):
            mask = np.zeros(len(con), dtype=bool)
            mask[mine] = True
            out.append(mask)
    return out
