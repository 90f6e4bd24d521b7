"""A ragdoll's sub-steps of one frame in one compiled call (numba, cached; imported by
engine.physics.step): each sub-step is RATTLE and the fast tests (jointed_step.
rattle_and_fast), the motors' rows where there are motors (motor_kernel.prepared), the
contacts' front and direct solve (jointed_contacts.front_and_direct, the motors of its
island in its system) followed by what contacts.finish does with its results where the
call alone can do it (the kept islands, last step's direct system and the iterative
islands' warm start carried, those islands solved by iterative_kernel.step), then the
motors no direct island took (motor_kernel.rest_into). The same kernels in the same order as
one call a sub-step with Python between, so the answers are theirs bit for bit; what it
saves is that Python (about a quarter of a falling ragdoll's frame) and the state boxed
and unboxed between the calls.

It stops at the first sub-step it cannot finish alone and hands that one back with
rattle_and_fast's outcome (SOLVED where the front ran): SHAKE must split (nothing changed), a fast body
may meet something, a box among the pairs, a direct system too big for the call, joints
to put back outside it, or an iterative island that did not converge (nothing of it
changed) or is being solved apart. The caller finishes that sub-step from there with the
stages (where the front ran, with the motors' rows it made and those its direct solve
took; else the stages make them); a sub-step at a time (a mouse spring's force before
each) is a call of one.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from engine.physics.iterative_kernel import step as iterative_step
from engine.physics.jointed_contacts import front_and_direct, nothing
from engine.physics.jointed_step import NOTHING, SOLVED, X_OUT, rattle_and_fast
from engine.physics.motor_kernel import none, prepared, rest_into

KEPT = 0    # the sub-step's contacts did not change the iterative islands' warm start
SET = 1     # it is the iterative islands' answer of the last sub-step
GONE = 2    # it is dropped (no contact outside the direct islands, or none at all)
H = 10      # ccd.maybe_fast's arguments after the state (ccd.fast_args): h, the turning mask, the ids, the radii


@njit(cache=True)
def sub_steps(count, rattle, fast, near, front, kept, iterative, unsettled, motors, loads):
    """Up to `count` sub-steps from the first one's arguments: `rattle` (JointSolver.
    step_args: the state in its body tuple, the new arrays last), `fast` (ccd.fast_args
    on those), `near` (ccd.near_args), `front` (contacts.front_fixed's four runs), `kept`
    (the islands' label, split, links; last step's direct system key, point, lambda; the
    iterative warm start's keys, anchors, impulses) and `iterative` (contacts.
    iterative_fixed's materials, masses and settings; `unsettled`: they are solved apart
    now, in three calls), `motors` (motor_step.kernel_args; none: arrays of none) with the
    `loads` (N + 1, 6) their rows balance. Each later sub-step starts from the last one's
    new arrays.

    Returns (sub-steps finished, the outcome of the one handed back (SOLVED where none
    was), the worst factorisation outcome, its front_and_direct results (empty where the
    front did not run), the state (x, q, v, w) it started from and the new state it
    reached, `kept` as the finished sub-steps left it, whether the direct system was
    replaced, the warm start's fate (KEPT, SET, GONE), the last finished sub-step's
    contacts (a, b, point, normal, depth), the motors' torques of the last sub-step they
    were solved in, and the motors' rows of the one handed back (none where the front
    did not run)). Its loop stays one function, past the usual
    60 lines: with a sub-step's RATTLE arguments made in a kernel of their own, the
    ragdoll's cold compile took 250 s to the hit against 216 s."""
    body = rattle[3]
    x0, q0, v0, w0 = body[0], body[1], body[2], body[3]
    x, q, v, w = rattle[X_OUT:]
    shapes, rules, step, solve = front
    label, split, links, key, point, lam = kept[0], kept[1], kept[2], kept[3], kept[4], kept[5]
    worst, replaced, warm = 0, False, KEPT
    con = (np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64), np.zeros((0, 3)), np.zeros((0, 3)),
           np.zeros(0))
    torque = np.zeros((len(motors[0]), 3))
    rows = none(len(x0))
    for s in range(count):
        if s:
            x0, q0, v0, w0 = x, q, v, w
            n = len(x0)
            x, q, v, w = np.empty((n, 3)), np.empty((n, 4)), np.empty((n, 3)), np.empty((n, 3))
        r = rattle[:3] + ((x0, q0, v0, w0) + body[4:],) + rattle[4:X_OUT] + (x, q, v, w)
        f = fast[:5] + (x, x0, q, q0, w) + fast[H:]
        done, _, outcome = rattle_and_fast(r, f, near)
        worst = max(worst, outcome)
        if done != NOTHING:   # SHAKE split, a fast body near something, or pairs the front cannot take
            return (s, done, worst, nothing(), (x0, q0, v0, w0), (x, q, v, w), kept, replaced, warm, con, torque,
                    none(len(x0)))
        done = SOLVED
        if len(motors[0]):   # the motors' rows after the integrator, for the direct islands and `rest`
            rows = prepared(motors, rattle[0], rattle[1], rattle[2], (x, q, v, w) + body[4:], loads, rattle[8])
        c = (q, x, w) + shapes + (label, split, links) + rules + (v,) + step + (key, point, lam) + solve + (rows,)
        out = front_and_direct(*c)
        # front_and_direct's results, as contacts.front_results takes them in
        (rot, whole, ca, cb, p, normal, depth, _, _, _, _, linked, new_label, new_split, new_links, exact, ids, _,
         _, solved, new_lam, new_key, new_point, again, _, projected, p_outcome, took, m_lam) = out
        if not whole or (not solved and len(ids)) or (again and not projected):
            return s, done, worst, out, (x0, q0, v0, w0), (x, q, v, w), kept, replaced, warm, con, torque, rows
        if linked:
            here = (new_label, new_split, new_links)
        else:
            here = (label, split, links)
        ok, fate, warm_now, q_now = _iterative(exact, ca, cb, p, normal, depth, here[0], x, rot, v, w, q, iterative,
                                               kept[6:], unsettled)
        if not ok:
            return s, done, worst, out, (x0, q0, v0, w0), (x, q, v, w), kept, replaced, warm, con, torque, rows
        if projected:
            worst = max(worst, p_outcome)
        label, split, links = here
        if solved:
            key, point, lam, replaced = new_key, new_point, new_lam, True
        warm, q = fate, q_now
        con = (ca, cb, p, normal, depth)
        kept = (label, split, links, key, point, lam) + warm_now
        if len(motors[0]):   # the motors no direct island took
            torque = rest_into(rows, took, m_lam, v, w, body[4], motors)
    return count, SOLVED, worst, nothing(), (x0, q0, v0, w0), (x, q, v, w), kept, replaced, warm, con, torque, rows


@njit(cache=True)
def _iterative(exact, ca, cb, p, normal, depth, label, x, rot, v, w, q, iterative, warm, unsettled):
    """contacts.finish's iterative islands for one sub-step: the contacts `exact` leaves
    (a ball beside the ragdoll) solved by iterative_kernel.step from the warm start `warm`
    with `iterative`'s fixed arguments (x, v, w moved in place). Returns whether that was
    done here (not where they are solved apart, `unsettled`, or did not converge: then
    nothing changed), the warm start's fate (SET, or GONE where no contact was left), the
    warm start and the new q."""
    picked = 0
    for k in range(len(exact)):
        if exact[k]:
            picked += 1
    if picked == len(ca):   # contacts.finish drops the warm start where nothing is left
        return True, GONE, (np.zeros(0, dtype=np.int64), np.zeros((0, 3)), np.zeros((0, 3))), q
    if unsettled:   # in three calls with a tower's redo between them: the caller's
        return False, GONE, warm, q
    materials, masses, settings = iterative
    settled, wk, wl, wi, q_new, _ = iterative_step(*((exact, ca, cb, p, normal, depth, label) + materials
                                                     + (x, rot, v, w, q) + masses + warm + settings))
    return settled, SET, (wk, wl, wi), q_new
