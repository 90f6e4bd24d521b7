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
from engine.physics.island_system import IslandSystem, of
from engine.physics.restitution import bounce, thresholds

PASSES = 6           # contact solves alternated with the joints' velocity projection, at most


def solve(con: Contacts, limit_rows, b: Bodies, h: float, friction: np.ndarray, restitution: np.ndarray,
          held=None, between=None, reproject=None, strict: bool = False, gravity=None) -> np.ndarray | None:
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
    `gravity` (3,): positions follow the contacts' impulses over the step
    (contact_tuning.drift), as in the iterative islands, so a box on a jointed ramp holds
    like one on a fixed slope. A ragdoll's islands go to engine.physics.coupled_kernel.island
    instead."""
    rows_of = _rows(con, limit_rows, b.x, b.inv_mass, b.inv_inertia_world(), friction, restitution)
    if rows_of is None:
        return np.zeros(0, dtype=int)
    m, nc, n_b, ia, ib, eff, e, depth, _, island = rows_of
    u = _bounced(island, e, eff, depth, h, pad_zero(np.concatenate([b.v, b.w], axis=1)))
    start_v = b.v.copy()
    target = _target(depth, h)
    touched = np.unique(np.concatenate([ia, ib]))
    touched = touched[touched < n_b]
    alternate = between is not None and held is not None and bool(held[touched].any())
    held6 = None if held is None else np.repeat(np.append(held, False), 6)
    for _ in range(PASSES if alternate else 1):
        before = u
        du = island.settle(target, u, strict)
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
    moved = np.union1d(drifted, _push_out(b, h, bias_of(depth, nc, h), island))
    if alternate and held[moved].any():
        reproject()
    return touched


def _bounced(island: IslandSystem, e: np.ndarray, eff: np.ndarray, depth: np.ndarray, h: float,
             u: np.ndarray) -> np.ndarray:
    """The velocities u (N + 1, 6) after the one restitution rule's collision passes on
    the bouncy rows that approach fast (engine.physics.restitution; `eff` (m, 3): the
    rows' effective masses), flattened."""
    if e.any():
        fast = thresholds(depth, h)
        if np.any((e > 0.0) & (island.speeds(u)[0:3 * island.m:3] < fast)):
            u = u.copy()
            bounce(island.body, island.jac, island.wjt, np.ascontiguousarray(eff[:, 0]), e, fast, u)
    return u.reshape(-1)


def _target(depth: np.ndarray, h: float) -> np.ndarray:
    """Each row triple's target speeds: a contact (or limit) not yet touching may close
    its gap this step, not more; the tangents 0."""
    target = np.zeros(3 * len(depth))
    target[0::3] = np.where(depth < 0.0, depth / h, 0.0)
    return target


def bias_of(depth: np.ndarray, nc: int, h: float) -> np.ndarray:
    """The push-out's speed per row: the contacts' bounded (contact_tuning.push_speed),
    the limits' (after them) whole."""
    return np.concatenate([push_speed(depth[:nc], h), push_speed(depth[nc:], h, np.inf)])


def _rows(con: Contacts, limit_rows, x: np.ndarray, inv_mass: np.ndarray, inv_i: np.ndarray, friction,
          restitution: np.ndarray):
    """The contacts' and limits' rows (three per contact: normal and two tangents; one per
    limit) over bodies x, inv_mass, inv_i (N,), as an IslandSystem, built in one compiled
    call (engine.physics.island_rows.build, as a ragdoll's island is); None when there
    are none."""
    from engine.physics.island_rows import build

    la, lb, laxis, lgap = limit_rows
    nc = len(con)
    m = nc + len(la)
    if not m:
        return None
    n_b = len(x)
    ia = np.concatenate([con.a, la]).astype(np.int64)
    ib = np.concatenate([con.b, lb]).astype(np.int64)
    ib[ib < 0] = n_b
    inv_m = pad_zero(inv_mass)
    f = np.ascontiguousarray
    *_, eff, body, jac, wjt, k = build(
        ia, ib, nc, f(con.point, dtype=float), f(con.normal, dtype=float), f(laxis, dtype=float), pad_zero(x),
        inv_m, pad_zero(inv_i), np.zeros((0, 2, 6)), np.zeros((0, 2), dtype=np.int64))
    rest = np.append(restitution, 0.0)
    e = np.zeros(m)
    e[:nc] = np.maximum(rest[ia[:nc]], rest[ib[:nc]])
    depth = np.concatenate([con.depth, -lgap])
    mu = np.zeros(m)
    mu[:nc] = friction   # a limit has no tangent rows
    return m, nc, n_b, ia, ib, eff, e, depth, mu, of(body, jac, wjt, k, nc, m, mu, n_b + 1)


def _push_out(b: Bodies, h: float, bias: np.ndarray, island: IslandSystem) -> np.ndarray:
    """Penetration: split impulses on pseudo-velocities (normal rows only, the joints'
    rows held at 0) at `bias` per row (bias_of), then a position move at a bounded speed;
    returns the bodies moved."""
    from engine.physics.integrators import rotate_by

    if bias.max() <= 0.0:
        return np.zeros(0, dtype=int)
    pu = island.push(bias)[:len(b)]
    moving = (b.inv_mass > 0)[:, None]
    b.x = b.x + h * bounded(pu[:, :3]) * moving
    b.q = rotate_by(b.q, h * pu[:, 3:] * moving)
    return np.flatnonzero(np.any(pu != 0.0, axis=1) & moving[:, 0])
