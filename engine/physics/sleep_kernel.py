"""Sleep's per-frame count compiled (numba, cached; it compiles at the first frame a body
can sleep in): which bodies were slow this frame and their still frames, in one call
instead of some eight numpy calls a frame. The speeds' squares come in from numpy
(np.einsum, as sleep has always summed them), so the thresholds see the same numbers."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def count_still(vv, ww, linear2, angular2, can_sleep, asleep, still, frames):
    """Per body: slow (vv < linear2, ww < angular2, can sleep, awake), its still frames
    one more where slow and 0 where not (a new array of still's dtype), and whether any
    slow body has been still `frames` frames or more."""
    n = len(vv)
    if len(ww) != n or len(can_sleep) != n or len(asleep) != n or len(still) != n:
        raise ValueError("sleep: the bodies' arrays differ in length")
    slow = np.empty(n, dtype=np.bool_)
    out = np.empty_like(still)
    ready = False
    for i in range(n):
        slow[i] = vv[i] < linear2 and ww[i] < angular2 and can_sleep[i] and not asleep[i]
        out[i] = still[i] + 1 if slow[i] else 0
        if slow[i] and out[i] >= frames:
            ready = True
    return slow, out, ready
