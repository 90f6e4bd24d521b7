"""A direct island's rows in one compiled call (numba, cached): the contacts' row
triples from the iterative solver's own builder (engine.physics.pgs.prepare), the near
limits' one row each after them, the joints' rows last, as sides with their Delassus
matrix (engine.physics.island_kernel.sides, delassus), inside engine.physics.
coupled_kernel's sub-step: one compiled call instead of some thirty numpy ones."""

from __future__ import annotations

import numpy as np
from numba import njit

from engine.physics.island_kernel import delassus, sides
from engine.physics.pgs import prepare


@njit(cache=True)
def build(ia, ib, nc, point, normal, laxis, x, inv_m, inv_i, jb, jside):
    """The m = nc + L rows' triples (lin, ang_a, ang_b, resp_a, resp_b (m, 3, 3), eff
    (m, 3)) of nc contacts (point, normal) and L limits (laxis: (w_a - w_b) . axis, no
    tangent rows), bodies ia, ib (m,) with the world padded as the last of x, inv_m,
    inv_i; then the sides (body, jac, wjt) with the joints' rows (jb, jside) and K."""
    m = len(ia)
    lin = np.zeros((m, 3, 3))
    ang_a, ang_b = np.zeros((m, 3, 3)), np.zeros((m, 3, 3))
    resp_a, resp_b, eff = np.zeros((m, 3, 3)), np.zeros((m, 3, 3)), np.zeros((m, 3))
    if nc:
        c_lin, c_aa, c_ab, c_ra, c_rb, c_eff = prepare(ia[:nc], ib[:nc], point, normal, x, inv_m, inv_i)
        lin[:nc], ang_a[:nc], ang_b[:nc] = c_lin, c_aa, c_ab
        resp_a[:nc], resp_b[:nc], eff[:nc] = c_ra, c_rb, c_eff
    for t in range(m - nc):
        c = nc + t
        a, b = ia[c], ib[c]
        k = 0.0
        for d in range(3):
            ang_a[c, 0, d] = ang_b[c, 0, d] = laxis[t, d]
        for d in range(3):
            ra = inv_i[a, d, 0] * laxis[t, 0] + inv_i[a, d, 1] * laxis[t, 1] + inv_i[a, d, 2] * laxis[t, 2]
            rb = inv_i[b, d, 0] * laxis[t, 0] + inv_i[b, d, 1] * laxis[t, 1] + inv_i[b, d, 2] * laxis[t, 2]
            resp_a[c, 0, d], resp_b[c, 0, d] = ra, rb
            k += laxis[t, d] * (ra + rb)
        eff[c, 0] = 1.0 / k if k > 1e-12 else 0.0
    body, jac, wjt = sides(ia, ib, lin, ang_a, ang_b, resp_a, resp_b, inv_m, jb, jside, inv_i)
    return lin, ang_a, ang_b, resp_a, resp_b, eff, body, jac, wjt, delassus(body, jac, wjt)
