"""The exact contact solve, for the islands that touch jointed bodies or hinge limits
(a crate on a rope bridge, a door on its limit, a Newton's cradle): small systems where a
direct solve per island is cheap and alternating with the joints' projection matters.
Every other island goes to the iterative solver (engine.physics.pgs). The system here
is over the island's own bodies only, never the scene's; its contact rows come from the
iterative solver's own compiled builder (pgs.prepare), the near limits' rows after them.

1. Collisions: the one restitution rule (engine.physics.restitution, compiled): passes
   over the contacts that approach faster than BOUNCE_SPEED, each given the impulse
   that reverses its normal speed times the pair's restitution, until no contact
   approaches (Guendelman, Bridson and Fedkiw's collision step). One pass after another
   carries a hit down a row of touching balls: a Newton's cradle.
2. Resting contact and friction, directly: the impulses that stop every contact's
   relative velocity (normal and both tangents) come from one linear solve of
   (J W J^T + eps) lambda = -J u; contacts that would pull are dropped and the solve
   repeated (an active set). Four corners on a face are redundant rows; the tiny
   regularisation picks the least-norm, symmetric share, so a stack stands still.
3. Where the direct answer leaves a friction disc (sliding), projected Gauss-Seidel
   takes over from it on the same rows (engine.physics.island_kernel.gauss_seidel:
   normal >= 0, each contact's two friction impulses inside the disc of radius mu times
   the normal one, the one friction model) until the largest change is under 1e-9 N s.
4. Penetration: positions follow the impulses over the step (contact_tuning.drift, as
   in the iterative islands), and the normal rows on pseudo-velocities that move the
   positions only (split impulses) remove BETA of the depth beyond SLOP per step,
   adding no energy.
"""

from __future__ import annotations

import numpy as np

from engine.physics.bodies import Bodies, pad_zero
from engine.physics.collide import Contacts
from engine.physics.contact_tuning import bounded, drift, push_speed  # one set of tunings for both solvers
from engine.physics.island_system import IslandSystem, system
from engine.physics.pgs import prepare
from engine.physics.restitution import bounce, thresholds

PASSES = 6           # contact solves alternated with the joints' velocity projection, at most


def solve(con: Contacts, limit_rows, b: Bodies, h: float, friction: np.ndarray, restitution: np.ndarray,
          held=None, between=None, reproject=None, strict: bool = False, joint_rows=None,
          gravity=None, memory: dict | None = None) -> np.ndarray | None:
    """Apply the contacts' (and the near hinge limits' rows, see engine.physics.limits)
    impulses and position corrections on bodies `b` (an island's own, see
    engine.physics.contacts); returns the bodies the contacts touched. `held` (N,) bool:
    bodies in joints; `friction` (M,) per contact; `restitution` (N,) per body. Where the
    impulses change a jointed body's velocity, `between()` (the joints' velocity
    projection) runs after them and the two alternate until the contacts hold too (at
    most PASSES times): alternating projections in the mass metric, converging on
    velocities both allow, so a crate on a rope bridge or a door on its limit comes to
    rest instead of buzzing. Where the push-out moves a jointed body, `reproject()`
    puts the joints back. `strict`: where the direct answer leaves a friction cone
    (something slides), change nothing and return None (the caller keeps its own answer).
    `joint_rows` (blocks (R, 2, 6), bodies (R, 2), as engine.physics.constraints.blocks
    gives them): the joints' velocity rows, solved in the same system as equalities
    (J u = 0) instead of alternating, wherever the direct answer stays inside the
    friction cones (a ragdoll: many limits and joints pulling on each other). `gravity`
    (3,): positions follow the contacts' impulses over the step (contact_tuning.drift),
    as in the iterative islands, so a box on a jointed ramp holds like one on a fixed
    slope. `memory`: the coupled system's warm start (engine.physics.contacts_coupled.
    impulses)."""
    rows_of = _rows(con, limit_rows, b, friction, restitution)
    if rows_of is None:
        return np.zeros(0, dtype=int)
    m, nc, n_b, ia, ib, inv_m, inv_i, lin, ang_a, ang_b, resp_a, resp_b, eff, e, depth, friction = rows_of

    island = system(ia, ib, lin, ang_a, ang_b, resp_a, resp_b, inv_m, inv_i, n_b,
                    joint_rows if joint_rows is not None and len(joint_rows[0]) else None)
    coupled = len(island.body) > 3 * m   # the joints' rows in the same system (engine.physics.contacts_coupled)
    u = pad_zero(np.concatenate([b.v, b.w], axis=1)).reshape(-1)
    start_v = b.v.copy()
    fast = thresholds(depth, h)
    if np.any((e > 0.0) & (island.speeds(u)[0:3 * m:3] < fast)):  # a bouncy hit: the one restitution rule
        u = u.reshape(-1, 6).copy()
        bounce(island.body, island.jac, island.wjt, eff[:, 0], e, fast, u)
        u = u.reshape(-1)
    # a contact (or limit) not yet touching may close its gap this step, not more
    target = np.zeros(3 * m)
    target[0::3] = np.where(depth < 0.0, depth / h, 0.0)
    touched = np.unique(np.concatenate([ia, ib]))
    touched = touched[touched < n_b]
    alternate = between is not None and held is not None and bool(held[touched].any())
    held6 = None if held is None else np.repeat(np.append(held, False), 6)
    for _ in range(PASSES if alternate else 1):
        before = u
        if coupled:
            from engine.physics.contacts_coupled import impulses

            u = u + impulses(island, target, u, friction, memory)
            b.v[:] = u.reshape(-1, 6)[:n_b, :3]
            b.w[:] = u.reshape(-1, 6)[:n_b, 3:]
            break
        du = island.settle(target, u, friction, strict)
        if du is None:
            return None
        u = u + du
        b.v[:] = u.reshape(-1, 6)[:n_b, :3]
        b.w[:] = u.reshape(-1, 6)[:n_b, 3:]
        if not alternate or np.abs(u - before)[held6].max() < 1e-12:
            break  # no jointed body's velocity changed: the joints still hold
        between()
        u = pad_zero(np.concatenate([b.v, b.w], axis=1)).reshape(-1)
        if np.all(island.speeds(u)[0:3 * m:3] >= target[0::3] - 1e-6):
            break

    drifted = drift(b.x, b.inv_mass, b.v - start_v, gravity, h)
    moved = np.union1d(drifted, _push_out(b, h, depth, island, nc))
    if alternate and held[moved].any():
        reproject()
    return touched


def _rows(con: Contacts, limit_rows, b: Bodies, friction, restitution):
    """The contacts' and limits' rows (three per contact: normal and two tangents; one per
    limit) with their responses and effective masses, or None when there are none."""
    la, lb, laxis, lgap = limit_rows
    nc = len(con)
    m = nc + len(la)
    if not m:
        return None
    n_b = len(b)
    ia = np.concatenate([con.a, la])
    ib = np.where(np.concatenate([con.b, lb]) < 0, n_b, np.concatenate([con.b, lb]))
    xp = pad_zero(b.x)
    inv_m = pad_zero(b.inv_mass)
    inv_i = pad_zero(b.inv_inertia_world())
    lin = np.zeros((m, 3, 3))              # per row: the linear part, then the angular ones
    ang_a, ang_b = np.zeros((m, 3, 3)), np.zeros((m, 3, 3))
    resp_a, resp_b, eff = np.zeros((m, 3, 3)), np.zeros((m, 3, 3)), np.zeros((m, 3))
    if nc:   # the contacts' rows: built as the iterative islands build theirs (one builder, compiled)
        ca, cb = ia[:nc].astype(np.int64), ib[:nc].astype(np.int64)
        lin[:nc], ang_a[:nc], ang_b[:nc], resp_a[:nc], resp_b[:nc], eff[:nc] = prepare(
            ca, cb, np.ascontiguousarray(con.point), np.ascontiguousarray(con.normal), xp, inv_m, inv_i)
    if len(la):   # a limit: (w_a - w_b) . axis, no tangent rows
        ang_a[nc:, 0] = ang_b[nc:, 0] = laxis
        resp_a[nc:, 0] = np.einsum("mij,mj->mi", inv_i[ia[nc:]], laxis)
        resp_b[nc:, 0] = np.einsum("mij,mj->mi", inv_i[ib[nc:]], laxis)
        k = np.einsum("mi,mi->m", laxis, resp_a[nc:, 0] + resp_b[nc:, 0])
        eff[nc:, 0] = np.where(k > 1e-12, 1.0 / np.maximum(k, 1e-12), 0.0)
    e = np.zeros(m)
    e[:nc] = np.maximum(restitution[con.a], np.append(restitution, 0.0)[ib[:nc]])
    depth = np.concatenate([con.depth, -lgap])
    friction = np.concatenate([np.broadcast_to(friction, nc), np.zeros(len(la))])  # a limit has no tangent rows
    return m, nc, n_b, ia, ib, inv_m, inv_i, lin, ang_a, ang_b, resp_a, resp_b, eff, e, depth, friction


def _push_out(b: Bodies, h: float, depth: np.ndarray, island: IslandSystem, nc: int) -> np.ndarray:
    """Penetration: split impulses on pseudo-velocities (normal rows only, the joints'
    rows held at 0), then a position move of BETA of each depth beyond SLOP (contacts'
    at a bounded speed; the nc contacts come before the limits, whose angles are put
    back whole); returns the bodies moved."""
    from engine.physics.integrators import rotate_by

    bias = np.concatenate([push_speed(depth[:nc], h), push_speed(depth[nc:], h, np.inf)])
    if bias.max() <= 0.0:
        return np.zeros(0, dtype=int)
    pu = island.push(bias)[:len(b)]
    moving = (b.inv_mass > 0)[:, None]
    b.x = b.x + h * bounded(pu[:, :3]) * moving
    b.q = rotate_by(b.q, h * pu[:, 3:] * moving)
    return np.flatnonzero(np.any(pu != 0.0, axis=1) & moving[:, 0])
