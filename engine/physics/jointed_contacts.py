"""A jointed world's contacts from the front to the direct solve in one compiled call
(numba, cached; engine.physics.jointed_frame calls it after each sub-step's RATTLE,
engine.physics.contacts where the stages run): the front's stages (contact_front.front:
rotations, broadphase, narrow phase, near limits, islands, the pick), then, where the
picked islands fit the direct solve's size bound, coupled_kernel.picked on them and the
joints put back (rattle_kernel.project_positions). The same kernels in the same order as
the calls they replace, so the answers are theirs bit for bit; what it saves is the
contacts boxed for Python and unboxed again between them, and the Python between the
calls.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from engine.physics.contact_front import front
from engine.physics.coupled_kernel import first_rows, picked, row_count
from engine.physics.rattle_kernel import project_positions


@njit(cache=True)
def nothing():
    """front_and_direct's results where it did not run: nothing found, no islands."""
    e_i, e_f, e_b = np.zeros(0, dtype=np.int64), np.zeros(0), np.zeros(0, dtype=np.bool_)
    e_3 = np.zeros((0, 3))
    return (np.zeros((0, 3, 3)), False, e_i, e_i, e_3, e_3, e_f, e_i, e_i, e_3, e_f, False, e_i, e_b,
            np.zeros((0, 2), dtype=np.int64), e_b, e_i, e_i, e_b, False, e_f, e_i, e_3, False, e_i, False, np.int64(0),
            e_b, e_f)


@njit(cache=True)
def front_and_direct(q, x, w, inv_mass, kind, half, radius, height, group, orders, skip_keys, grow, floor, margin,
                     h_a, h_b, h_axis_b, h_rest, h_lo, h_hi, c_a, c_b, c_axis_a, c_axis_b, c_ref_a, c_ref_b, c_swing,
                     c_lo, c_hi, lim_margin, reach, label, split, links, held, cons, most_rows, mu_body, friction,
                     rest, v, inertia, h, cap, tune, old_key, old_point, old_lam, warm_reach, resting, spin,
                     iterations, warm_iterations, tol, project, pat, kept, mass, jointed, project_tol, project_its,
                     motors):
    """contact_front.front on the bodies (q, x, w, inv_mass) and shapes, with the joints
    `cons` (constraints.arrays) to follow; then, where its contacts are all round (done),
    it picked an island and the rows of the direct solve (three a contact, one a limit,
    the joints' that reach it: direct_rows) number at most `most_rows`, coupled_kernel.picked on
    them with x, q, v, w written in place (its remaining arguments as it takes them);
    where that moved a jointed body and `project`, the joints put back in place
    (rattle_kernel.project_positions on the joints' solver's pat, kept, with the bodies'
    mass and the jointed bodies). Returns the front's 19 results, whether the direct
    solve ran, picked's first five (empty where it did not run), whether the joints were
    put back with the projection's factorisation outcome, and which of the `motors`' rows
    (motor_kernel.prepared) the direct solve took with their impulses."""
    (rot, done, ca, cb, point, normal, depth, la, lb, axis, gap, linked, label, split, links, exact, ids, where,
     on) = front(q, x, w, inv_mass, kind, half, radius, height, group, orders, skip_keys, grow, floor, margin, h_a,
                 h_b, h_axis_b, h_rest, h_lo, h_hi, c_a, c_b, c_axis_a, c_axis_b, c_ref_a, c_ref_b, c_swing, c_lo,
                 c_hi, lim_margin, reach, label, split, links, held, cons[1], cons[2])
    lam, key, p, again, touched = np.zeros(0), np.zeros(0, dtype=np.int64), np.zeros((0, 3)), False, ids[:0]
    took, m_lam = np.zeros(len(motors[0]), dtype=np.bool_), np.zeros(len(motors[0]))
    solved = done and len(ids) > 0 and direct_rows(exact, la, on, cons) <= most_rows
    if solved:
        lam, key, p, again, touched, took, m_lam = picked(
            exact, ids, where, on, ca, cb, point, normal, depth, la, lb, axis, gap, mu_body, friction, rest, cons, held,
            x, q, v, w, inv_mass, inertia, h, cap, tune, old_key, old_point, old_lam, warm_reach, resting, spin,
            iterations, warm_iterations, tol, motors)
    projected, outcome = False, 0
    if again and project:
        body = (x, q, v, w, inv_mass, mass, inertia, jointed)
        outcome = project_positions(cons, pat, kept, body, project_tol, project_its)[1]
        projected = True
    return (rot, done, ca, cb, point, normal, depth, la, lb, axis, gap, linked, label, split, links, exact, ids,
            where, on, solved, lam, key, p, again, touched, projected, outcome, took, m_lam)


@njit(cache=True)
def direct_rows(exact, la, on, cons) -> int:
    """The direct solve's size (contacts.DIRECT_ROWS' count): three rows a picked contact,
    one a near limit, and the rows of the joints `on`."""
    rows = len(la)
    for c in range(len(exact)):
        if exact[c]:
            rows += 3
    first, end = cons[7], first_rows(cons, row_count(cons))
    for k in range(len(on)):
        if on[k]:
            rows += end[k] - first[k]
    return rows
