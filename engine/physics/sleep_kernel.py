"""Sleep's per-frame count compiled (numba, cached; it compiles at the first frame a body
can sleep in): which bodies were slow this frame and their still frames, in one call
instead of some eight numpy calls a frame, the speeds' squares summed inside it, x, y, z
in turn as sleep.speed2 sums them (two einsums a frame less: a third of a hanging
chain's sleep stage)."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def count_still(v, w, linear2, angular2, can_sleep, asleep, still, frames):
    """Per body of velocities v and angular velocities w (N, 3): slow (|v|^2 < linear2,
    |w|^2 < angular2, can sleep, awake), its still frames one more where slow and 0 where
    not (a new array of still's dtype), and whether any slow body has been still `frames`
    frames or more."""
    n = len(v)
    if len(w) != n or len(can_sleep) != n or len(asleep) != n or len(still) != n:
        raise ValueError("sleep: the bodies' arrays differ in length")
    slow = np.empty(n, dtype=np.bool_)
    out = np.empty_like(still)
    ready = False
    for i in range(n):
        vv = v[i, 0] * v[i, 0] + v[i, 1] * v[i, 1] + v[i, 2] * v[i, 2]
        ww = w[i, 0] * w[i, 0] + w[i, 1] * w[i, 1] + w[i, 2] * w[i, 2]
        slow[i] = vv < linear2 and ww < angular2 and can_sleep[i] and not asleep[i]
        out[i] = still[i] + 1 if slow[i] else 0
        if slow[i] and out[i] >= frames:
            ready = True
    return slow, out, ready
