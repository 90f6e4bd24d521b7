"""Contacts as inequality constraints, solved each step after the joints, island by island.

The contacts (engine.physics.collide: broadphase, then the narrow phase) are grouped into
islands: bodies joined by contacts, fixed bodies, sleepers and the floor not joining
them. An island that touches a jointed body or a near limit (a crate on a rope bridge, a
door on its limit, a Newton's cradle, a ragdoll) and a tower the iterations leave
unsettled are solved directly, with every joint reaching them in the same system
(engine.physics.coupled_kernel: one compiled call); every other island goes to the
compiled iterative solver (engine.physics.pgs: sequential impulses on sparse rows, warm
started from last step's impulses, stopped by a relative tolerance, split impulses for
penetration). Both take their rows' rules from engine.physics.contact_rules. No matrix
over the whole scene is ever formed.
"""

from __future__ import annotations

import math

import numpy as np

from engine.physics import collide, islands, iterative_kernel, joint_kernels
from engine.physics.bodies import Bodies, pad_zero
from engine.physics.collide import MARGIN, Colliders, Contacts
from engine.physics.cone_twist import limit_arrays
from engine.physics.constraints import arrays, from_rows
from engine.physics.contact_front import union
from engine.physics.contact_tuning import PUSH_SPEED, TUNE
from engine.physics.joint_solver import NO_PROJECTION
from engine.physics.limits import MARGIN as LIMIT_MARGIN
from engine.physics.motor_step import NO_ROWS
from engine.physics.near_limits import NO_LIMITS, no_limits, world_limits
from engine.physics.near_limits import rows as limit_rows
from engine.physics.towers import unsettled

TOLERANCE = 1e-9     # relative: an island's passes stop when no impulse changes by more than this share
ITERATIONS = 800     # passes at most per island (velocities; the split impulses the same) ...
BUDGET = 24000       # ... and at most this many contact updates per island: a big pile's islands
                     # stop early (warm starting carries the rest on), small ones converge fully
RESTING = 0.05       # m/s: an island none of whose bodies moves faster rests (a step's gravity is 0.04):
                     # a tower the iterations left unsettled is solved directly (engine.physics.towers) ...
WARM_REACH = 0.02    # metres: last step's contact within this of a new one (in body a's frame) warm starts it
SPIN_RESTING = 0.5   # rad/s: ... and a coupled island (a ragdoll) slower than this and RESTING warm starts its
                     # Gauss-Seidel from last step's impulses
REACH = 4            # sub-steps: a limit the bodies close on within this many steps gets its row
DIRECT_ROWS = 250    # rows at most in the direct solve (three a contact, one a limit, the joints'): past it
                     # (a long chain lying on the floor) the contacts are swept iteratively and the joints'
                     # positions put back after them, the limits still solved directly


def solve(c: Colliders, b: Bodies, h: float, limits=None, held=None, reproject=None, joints=None,
          gravity=None, motors=None) -> np.ndarray:
    """Find this step's contacts (and the hinge and cone-twist limits that are near), solve
    them island by island, keep the impulses for the next step's warm start; returns the
    bodies the contacts touched. `held` (N,) bool: bodies in `joints` (engine.physics.
    constraints.Joints) or driven by a motor (engine.physics.awake.view), whose islands
    are solved directly, the joints' rows with their contacts and limits in one system;
    `reproject()` puts the joints' positions back where the push-out moved a jointed
    body. `gravity` (3,): the step's drift under it is taken back where contacts
    cancel it, in every island (engine.physics.contact_tuning.drift). `motors`: the
    sub-step's motors' rows (motor_step.MotorRows, None: none); a direct island takes
    those on its bodies into its system and marks them taken."""
    jointed = held is not None and np.count_nonzero(held) > 0   # a tenth of ndarray.any's cost on small masks
    front = _front(c, b, h, limits, held, joints, gravity, reproject, motors) if jointed else None
    return finish(c, b, h, limits, held, reproject, joints, gravity, front, motors)


def finish(c: Colliders, b: Bodies, h: float, limits, held, reproject, joints, gravity, front,
           motors=None) -> np.ndarray:
    """`solve` after its front: with `front` (front_results': a jointed world's stages to
    the direct solve made in one compiled call) the islands it left, else every stage from
    the rotations on; returns the bodies the contacts touched."""
    count = np.count_nonzero
    jointed = held is not None and count(held) > 0
    if front is not None:   # a jointed world's stages to the direct solve in one compiled call
        rot, con, lim, label, picked, solved = front
    else:
        rot = joint_kernels.rotations(np.ascontiguousarray(b.q, dtype=np.float64))   # compiled: 1 us, not 5
        con = collide.find(c, b, rot)
        lim = limit_rows(limits, b, REACH * h)
        label = islands.link(c.islands, con.a, con.b, b.inv_mass > 0)   # kept step to step (engine.physics.islands)
        picked = solved = None
    c.cache["contacts"] = con   # for inspection (World.contacts)
    if not len(con) and not len(lim[0]):
        c.cache.pop("warm", None)
        return NO_LIMITS[0]
    exact, touched, coupled = None, [], joints
    if solved is not None:   # the direct solve ran in the front's call
        exact = picked[0]
        touched.append(_kept(c, "coupled", solved, reproject))
    elif jointed or len(lim[0]):   # the islands to solve directly, picked compiled
        exact, ids, where, on = picked or _pick(label, held, lim, con, joints)
        if len(ids) and _direct_rows(exact, lim, on, joints) > DIRECT_ROWS:   # too big: the limits alone
            exact, ids, where, on = _pick(label, None, lim, con, None)
            coupled = None
        if len(ids):
            touched.append(_direct(c, "coupled", b, con, exact, lim, ids, where, on, h, held, reproject, coupled,
                                   gravity, motors if coupled is not None else None))
    if exact is None or count(exact) < len(con):
        touched.append(_iterative(c, b, rot, con, label, h, gravity, _NO_HELD if exact is None else exact))
        if jointed and coupled is None and reproject is not None:   # a system too big: its push-out moved
            reproject()                                             # jointed bodies, the joints put back
    else:
        c.cache.pop("warm", None)
    if not touched:
        return NO_LIMITS[0]
    return touched[0] if len(touched) == 1 else union(*touched)


def _direct_rows(exact: np.ndarray, lim, on: np.ndarray, joints) -> int:
    """The direct solve's size (jointed_contacts.direct_rows: three rows a picked contact,
    one a near limit, the rows of the joints `on`)."""
    from engine.physics.jointed_contacts import direct_rows

    return int(direct_rows(exact, lim[0], on, _NO_CONS if joints is None else arrays(joints)))


_NO_JOINTS = np.zeros(0, dtype=np.int64)
_NO_HELD = np.zeros(0, dtype=bool)   # no jointed body; as _iterative's `skip`, no contact left out
_NO_ON = _NO_HELD                     # no joint reaching a direct island (for _NO_CONS)


def _front(c: Colliders, b: Bodies, h: float, limits, held, joints, gravity, reproject=None, motors=None):
    """rotations, collide.find, near_limits.rows, islands.link, _pick and, where it fits, the
    direct solve (_direct's coupled_kernel.picked) in one compiled call (engine.physics.
    jointed_contacts.front_and_direct) for a jointed world (the caller's test) whose limits
    are a World's (a ragdoll's sub-step): front_results' tuple, or None where the separate
    stages run (front_args')."""
    from engine.physics.jointed_contacts import front_and_direct

    fixed = front_fixed(c, b, h, limits, held, joints, gravity, reproject, front_and_direct)
    args = front_args(c, b.x, b.q, b.v, b.w, fixed, NO_ROWS if motors is None else motors.args)
    return None if args is None else front_results(c, front_and_direct(*args), reproject, motors)


def front_fixed(c: Colliders, b: Bodies, h: float, limits, held, joints, gravity, reproject, kernel) -> tuple | None:
    """The parts of jointed_contacts.front_and_direct's arguments that stay put over a
    frame's sub-steps (the shapes, materials, limits, joints and settings, in four runs of
    its arguments; `front_args` adds the state and what the last sub-step left), the
    joints put back in the call where `reproject` is an integrators.Reprojection; None
    where the separate stages run (no collisions, no limits, the broadphase's order not
    made yet). `kernel`: the compiled call they are for (its cold-cache notice)."""
    if not c.collisions:
        return None
    lims = world_limits(limits)
    if not _order_kept(c, len(b)) or lims is None or lims[0] is lims[1] is None:
        return None   # without limits (a hanging chain) the stages apart skip the narrow phase where nothing is near
    from engine.physics import coupled_kernel as cc

    if "announced" not in c.cache:
        c.cache["announced"] = True
        _announce(kernel, joints)
    f = np.ascontiguousarray
    cons = _NO_CONS if joints is None or not len(joints.kind) else arrays(joints)
    kernel_args = getattr(reproject, "kernel_args", None)
    project = None if kernel_args is None or joints is None else kernel_args()
    shapes = (f(b.inv_mass, dtype=float), f(c.kind, dtype=np.int64), f(c.half, dtype=float), f(c.radius, dtype=float),
              f(c.height, dtype=float), f(c.group, dtype=np.int64), c.broad.orders, c.broad.skip_keys, GROW, c.floor,
              MARGIN, *limit_arrays(*lims), LIMIT_MARGIN, float(REACH * h))
    rules = (held, cons, DIRECT_ROWS, c.mu, float(c.friction), f(c.restitution, dtype=float))
    step = (f(b.inertia, dtype=float), h, _drift_cap(gravity, h), TUNE)
    solve = (WARM_REACH, RESTING, SPIN_RESTING, cc.ITERATIONS, cc.WARM_ITERATIONS, cc.TOLERANCE, project is not None,
             *(project or NO_PROJECTION))
    return shapes, rules, step, solve


def front_args(c: Colliders, x, q, v, w, fixed, motor_rows) -> tuple | None:
    """front_and_direct's arguments: the bodies' state x, q, v, w (the arrays it writes in
    place), the kept islands and last sub-step's direct system between the runs of
    `fixed` (front_fixed's), the motors' rows (motor_kernel.prepared's) last; None where
    the separate stages run (`fixed` None, or a box among the shapes: its pairs are found
    apart)."""
    kept = None if fixed is None else carried(c)
    if kept is None:
        return None
    shapes, rules, step, solve = fixed
    return (q, x, w) + shapes + kept[0][:3] + rules + (v,) + step + kept[0][3:6] + solve + (motor_rows,)


def front_results(c: Colliders, out: tuple, reproject, motors=None) -> tuple | None:
    """front_and_direct's results `out` taken in: the islands where they changed, the
    projection's warning, the motors' rows the direct solve took (on `motors`,
    motor_step.MotorRows); (rot, contacts, limit rows, labels, picked, the direct solve's
    results or None where it is left to `finish`), or None where a box among the pairs
    sends the stages apart from now on."""
    (rot, done, ca, cb, point, normal, depth, la, lb, axis, gap, linked, label, split, links, exact, ids, where, on,
     solved, *direct, projected, outcome, took, m_lam) = out
    if solved and motors is not None:
        motors.took, motors.lam = took, m_lam
    if projected:
        reproject.warn(outcome)
    if not done:   # a box among the pairs: from now on the stages run apart
        c.cache["boxes"] = True
        return None
    isl = c.islands
    if linked:   # the islands changed (new arrays, as islands.link makes them)
        isl.label, isl.split, isl.links = label, split, links
    return (rot, Contacts(ca, cb, point, normal, depth), (la, lb, axis, gap), isl.label, (exact, ids, where, on),
            (*direct, projected) if solved else None)


def apart_args(c: Colliders, b: Bodies, limits) -> tuple | None:
    """engine.physics.jointed_step.sub_step's broadphase arguments (the bounds' growth,
    the kept order, the collision groups, the skipped pairs) for a world with neither a
    floor nor a limit that could make a row, whose order is kept where bodies collide;
    None where the stages run (`solve`)."""
    if c.floor or not no_limits(limits) or (c.collisions and not _order_kept(c, len(b))):
        return None
    return GROW, c.broad.orders if c.collisions else _NO_ORDERS, c.group, c.broad.skip_keys


def _order_kept(c: Colliders, n: int) -> bool:
    """Whether the broadphase's order is made for these n bodies (at least two: a pair)
    and can be brought up to date by the compiled sweep alone (broadphase.SweepAndPrune)."""
    orders = c.broad.orders
    return n >= 2 and orders is not None and orders.shape[1] == n


_NO_ORDERS = np.zeros((3, 0), dtype=np.int64)


def nothing_near(c: Colliders, b: Bodies) -> None:
    """What `finish` leaves where no pair is near, no floor and no limit: no contacts (for
    inspection), the islands' links of last step dropped, no warm start."""
    con = collide.no_contacts()
    islands.link(c.islands, con.a, con.b, b.inv_mass > 0)
    c.cache["contacts"] = con
    c.cache.pop("warm", None)


def forget(c: Colliders) -> None:
    """Drop all the contact solve carries from one step to the next (the iterative and
    direct warm starts, the last contacts, the iterative islands' three-call mode): a step
    that is undone leaves none of it (World.step)."""
    for name in ("warm", "coupled", "tower", "contacts", "unsettled"):
        c.cache.pop(name, None)


GROW = np.array([MARGIN])   # the broadphase's margin as its compiled bounds take it (broadphase._grow)


def _pick(label: np.ndarray, held, lim, con: Contacts, joints) -> tuple:
    """engine.physics.exact_pick.pick on this step's contacts and near limits: the
    contacts in islands with a jointed body or a near limit, and the direct solve's
    bodies (with every body `joints` reach from them)."""
    from engine.physics.exact_pick import pick

    cons = None if joints is None or not len(joints.kind) else arrays(joints)
    return pick(label, _NO_HELD if held is None else held, lim[0], lim[1], con.a, con.b,
                _NO_JOINTS if cons is None else cons[1], _NO_JOINTS if cons is None else cons[2])


def _redo_directly(c: Colliders, b: Bodies, con: Contacts, mask: np.ndarray, before_v: np.ndarray,
                   before_w: np.ndarray, h: float) -> None:
    """One tower's island (`mask` of `con`) solved directly from its velocities before the
    iterations (its drift left to the iterative islands' stage, which follows)."""
    ids = np.unique(np.concatenate([con.a[mask], con.b[mask]]))
    ids = ids[ids >= 0]
    where = np.full(len(b) + 1, -1, dtype=np.int64)
    where[ids] = np.arange(len(ids))
    b.v[ids], b.w[ids] = before_v[ids], before_w[ids]
    _direct(c, "tower", b, con, mask, NO_LIMITS, ids, where, _NO_ON, h, None, None, None, None)


def _direct(c: Colliders, name: str, b: Bodies, con: Contacts, exact: np.ndarray, lim, ids: np.ndarray,
            where: np.ndarray, on: np.ndarray, h: float, held, reproject, joints, gravity, motors=None) -> np.ndarray:
    """The direct islands on their bodies `ids` (where: their index among them), with the
    contacts `exact` picks of `con`, the near limits and the joints `on` that reach them:
    contacts, limits and joints in one system, solved with the drift and the push-out in
    one compiled call (engine.physics.coupled_kernel.picked, the rows' inputs made inside
    it); the joints put back where the push-out moved a jointed body. `name`: the cache
    entry its impulses are kept in for the next step's warm start; `motors`
    (motor_step.MotorRows): the motors' rows it may take, marked taken there."""
    from engine.physics import coupled_kernel as cc  # lazily: only a scene with such islands compiles it

    if "announced" not in c.cache:
        c.cache["announced"] = True
        _announce(cc.picked, joints)
    old = c.cache.get(name) or _NO_SYSTEM
    f = np.ascontiguousarray
    cons = _NO_CONS if joints is None else arrays(joints)
    lam, key, point, again, touched, took, m_lam = cc.picked(
        exact, ids, where, on, con.a, con.b, f(con.point, dtype=float), f(con.normal, dtype=float),
        f(con.depth, dtype=float), lim[0], lim[1], f(lim[2], dtype=float), f(lim[3], dtype=float), c.mu,
        float(c.friction), f(c.restitution, dtype=float), cons, _NO_HELD if held is None else held, b.x,
        b.q, b.v, b.w, f(b.inv_mass, dtype=float), f(b.inertia, dtype=float), h,
        _drift_cap(gravity, h), TUNE, old["key"], old["point"],
        old["lam"], WARM_REACH, RESTING, SPIN_RESTING, cc.ITERATIONS, cc.WARM_ITERATIONS, cc.TOLERANCE,
        NO_ROWS if motors is None else motors.args)
    if motors is not None:
        motors.took, motors.lam = took, m_lam
    return _kept(c, name, (lam, key, point, again, touched, False), reproject)


def _kept(c: Colliders, name: str, solved, reproject) -> np.ndarray:
    """After a direct solve (coupled_kernel.picked's lambda, key, points, whether it moved
    a jointed body, the bodies it touched, and whether its call put the joints back): its
    impulses kept under `name` for the next step's warm start, the joints put back where
    it moved one and its call did not; returns the bodies touched."""
    lam, key, point, again, touched, projected = solved
    _keep_system(c, name, key, point, lam)
    if again and not projected and reproject is not None:
        reproject()
    return touched


def _keep_system(c: Colliders, name: str, key: np.ndarray, point: np.ndarray, lam: np.ndarray) -> None:
    """A direct solve's system (its key, the contacts' points, the impulses) kept under
    `name` for the next step's warm start (`_NO_SYSTEM`'s form)."""
    c.cache[name] = {"key": key, "point": point, "lam": lam}


def _announce(kernel, joints) -> None:
    """The cold-cache notice for the direct solve's kernels, unless the joints' solver
    already gave its own (engine.physics.joint_solver: the same minute, said once)."""
    from engine.physics.kernel_cache import cached

    if cached(kernel) or (joints is not None and joints.cache.get("announced")):
        return
    from engine.core.system import log

    log.warning("physics: compiling the direct contact solve's kernels (numba; once per checkout, up to six minutes)")


def _drift_cap(gravity, h: float) -> float:
    """The drift's cap |g| h (0: no drift): np.linalg.norm's sqrt(g . g) without its
    checks (a microsecond and a half a call, twice a sub-step)."""
    return 0.0 if gravity is None else math.sqrt(float(np.dot(gravity, gravity))) * h


_NO_SYSTEM = {"key": np.zeros(0, dtype=np.int64), "point": np.zeros((0, 3)), "lam": np.zeros(0)}
_NO_CONS = arrays(from_rows([], np.zeros((0, 3)), np.zeros((0, 4))))   # no joints, in the kernels' form


def _iterative(c: Colliders, b: Bodies, rot: np.ndarray, con: Contacts, label: np.ndarray, h: float,
               gravity=None, skip: np.ndarray = _NO_HELD) -> np.ndarray:
    """The compiled stages (engine.physics.pgs, in engine.physics.iterative_kernel: one
    call where every island converges, else three) on the contacts of islands without
    joints (`con`'s, less those in `skip`: the direct islands'), their rows in the direct
    islands' sides form and swept by the same row update; towers the sweeps left
    unsettled solved directly in between (engine.physics.towers). A step that did not converge keeps the
    next ones on the three calls (Colliders.cache "unsettled") until one does."""
    ik = iterative_kernel
    n = len(b)
    f = np.ascontiguousarray
    old = c.cache.get("warm") or _NO_WARM
    materials, masses, settings = iterative_fixed(c, b, h, gravity)
    cap = settings[5]
    if not c.cache.get("unsettled"):   # the whole sub-step in one call where every island converges
        settled, *warm, q, touched = ik.step(
            skip, con.a, con.b, f(con.point, dtype=float), f(con.normal, dtype=float), f(con.depth, dtype=float),
            label, *materials, b.x, rot, b.v, b.w, f(b.q, dtype=float), *masses, *old, *settings)
        if settled:
            b.q = q
            c.cache["warm"] = tuple(warm)
            return touched
        c.cache["unsettled"] = True   # apart until the sweeps converge again (a tower: each step)
    from engine.physics.contact_rules import iterative as inputs

    ia, ib, point, normal, depth, lab, mu, e, fast, bias, touched = inputs(
        skip, con.a, con.b, f(con.point, dtype=float), f(con.normal, dtype=float), f(con.depth, dtype=float), n,
        label, c.mu, float(c.friction), f(c.restitution, dtype=float), h, TUNE)
    start_v = b.v.copy()
    body, jac, wjt, eff, lo, hi, bound, mus, lam, u, order, starts, done, keys, local = ik.solve(
        ia, ib, point, normal, depth, lab, b.x, rot, b.v, b.w, f(b.inv_mass, dtype=float), f(b.inertia, dtype=float),
        mu, e, fast, *old, WARM_REACH, h, TOLERANCE, BUDGET, ITERATIONS)
    if not done.all():
        con = Contacts(ia, np.where(ib == n, -1, ib), point, normal, depth)   # the contacts solved here
        body_speed = np.linalg.norm(pad_zero(start_v), axis=1)
        redo = unsettled(con, order, starts, done, np.maximum(body_speed[ia], body_speed[ib]), RESTING)
        before_w = b.w.copy()
        b.v[:], b.w[:] = u[:n, :3], u[:n, 3:]
        for mask in redo:
            _redo_directly(c, b, con, mask, start_v, before_w, h)
            bias[mask] = 0.0   # its push-out done
    else:
        b.v[:], b.w[:] = u[:n, :3], u[:n, 3:]
        c.cache.pop("unsettled", None)
    *warm, b.q = ik.settle(body, jac, wjt, eff, lo, hi, bound, mus, lam, order, starts, keys, local, b.x,
                           f(b.q, dtype=float), b.v - start_v, f(b.inv_mass, dtype=float), bias, cap, h, TOLERANCE,
                           BUDGET, ITERATIONS, PUSH_SPEED)
    c.cache["warm"] = tuple(warm)
    return touched


_NO_WARM = (np.zeros(0, dtype=np.int64), np.zeros((0, 3)), np.zeros((0, 3)))   # no last step to start from


def iterative_fixed(c: Colliders, b: Bodies, h: float, gravity) -> tuple:
    """iterative_kernel.step's arguments that stay put over a frame's sub-steps, in its
    three runs: the materials (after the labels), the masses (after the state) and the
    settings (after the warm start: reach, h, tolerance, budget, passes, drift cap, push)."""
    f = np.ascontiguousarray
    return ((c.mu, float(c.friction), f(c.restitution, dtype=float), TUNE),
            (f(b.inv_mass, dtype=float), f(b.inertia, dtype=float)),
            (WARM_REACH, h, TOLERANCE, BUDGET, ITERATIONS, _drift_cap(gravity, h), PUSH_SPEED))


def carried(c: Colliders) -> tuple | None:
    """What a sub-step hands the next, as jointed_frame.sub_steps carries it: the kept
    islands' label, split and links, the last direct system's key, points and impulses,
    the iterative islands' warm start (keys, anchors, impulses), and whether those islands
    are solved apart (unsettled); None where a box among the pairs sends the stages apart."""
    if c.cache.get("boxes"):
        return None
    isl, old = c.islands, c.cache.get("coupled") or _NO_SYSTEM
    return ((isl.label, isl.split, isl.links, old["key"], old["point"], old["lam"], *(c.cache.get("warm") or _NO_WARM)),
            bool(c.cache.get("unsettled")))


def carry(c: Colliders, kept: tuple, replaced: bool, warm: int, con: tuple) -> None:
    """`carried`'s state back from sub-steps a compiled caller made (`replaced`: the direct
    system is new; `warm`: jointed_frame's SET or GONE for the warm start), with the last
    sub-step's contacts (a, b, point, normal, depth) for inspection, as `finish` leaves them."""
    from engine.physics.jointed_frame import GONE, SET

    isl = c.islands
    isl.label, isl.split, isl.links = kept[:3]
    if replaced:
        _keep_system(c, "coupled", *kept[3:6])
    if warm == SET:
        c.cache["warm"] = tuple(kept[6:])
    elif warm == GONE:
        c.cache.pop("warm", None)
    c.cache["contacts"] = Contacts(*con)
