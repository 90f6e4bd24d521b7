"""One frame of a World in named stages (STAGES; `engine plugins SCENE` prints them
under the frame schedule): wake, then per sub-step the forces, the integrator, the sweep
of fast bodies, and the contacts' stages (engine.physics.contacts: pairs, narrow phase,
islands, prepare, restitution, warm start, solve, store impulses, drift, relax), the
joint motors' rows among them (prepared with the contacts', solved in the direct island
they are in, or alone where none holds them), then sleep and the finite check. Only the
joints and limits with a body awake are solved (engine.physics.awake); a frame in which
every body sleeps or is fixed steps nothing."""

from __future__ import annotations

import numpy as np

# by module, so a test may stand in for a stage
from engine.physics import awake, ccd, contacts, finite, integrators, islands, motor_step, sleep
from engine.physics.joint_solver import JointSolver
from engine.physics.joints_live import settle
from engine.physics.near_limits import no_limits

STAGES = (  # (name, what runs, whether it runs once per sub-step)
    ("wake", "sleeping islands a moving body can reach this frame wake whole, joints and all "
             "(sleep.before_frame); the joints and limits whose bodies all sleep are left out of the "
             "frame's solves (awake.view); with every body asleep or fixed the frame ends here", False),
    ("forces", "the caller's forces for the sub-step: the mouse spring", True),
    ("integrate", "the integrator: gravity, springs, joints held exactly (integrators.rattle)", True),
    ("sweep", "bodies moved or turned past their inner radius back to their time of impact: spheres "
              "by their centre, boxes and capsules by conservative advancement (ccd.sweep)", True),
    ("pairs", "broadphase pairs, sweep and prune kept step to step (broadphase)", True),
    ("narrow", "contact points, normals, depths (collide, box_box)", True),
    ("islands", "islands kept step to step: new contacts merge theirs at once, a lost one marks its island "
                "for a split, done lazily when part of it may sleep (islands.link); an island with a jointed "
                "body, a near limit or a body a motor drives (awake.view) is solved directly, every other one "
                "iteratively", True),
    ("prepare", "each contact's rows: normal, two tangents, effective masses, as sides (pgs.prepare, for "
                "every island; the direct islands add the near limits' and a ragdoll's joints' rows, "
                "island_rows); the joint motors' rows (implicit PD, each impulse within +-max_torque h) from the "
                "pose after the integrator, their responses through the joints' projection and the loads' half "
                "kick over the next drift in their targets (motor_step.prepare, motor_kernel.prepared)", True),
    ("restitution", "the one rule, before the solve: Guendelman-Bridson-Fedkiw collision passes on the "
                    "normal rows of bouncy pairs that approach faster than 0.2 m/s, until none does "
                    "(restitution_kernel.collision_passes)", True),
    ("warm start", "last step's impulses on the matching contacts (pgs.match; iterative islands), and "
                   "a still ragdoll's coupled rows from last step's (coupled_kernel)", True),
    ("solve", "per island, one friction model (a disc, |lambda_t| <= mu lambda_n): Gauss-Seidel on the "
              "sparse rows (pgs.solve_islands, row_sweep), or, for the islands solved directly "
              "and unsettled towers, one direct solve of their contacts, limits, joints and motors in one system "
              "(coupled_kernel: the joints' and motors' rows eliminated, an active set, the motors' torque "
              "bounds an outer one, island_motors) with the one Gauss-Seidel where it slides, compiled over the "
              "rows' sides (island_kernel); the motors no direct island takes (an island without contacts, a "
              "system past its size bound) solved alone through the joints' projection by the one solver "
              "(motor_step.rest, solver_kernels.direct_then_pgs)", True),
    ("store impulses", "kept for the next step's warm start (Colliders.cache)", True),
    ("drift", "positions follow the contacts' impulses over the step, in every island "
              "(contact_tuning.drift; a motor's share acts over the next drift, not this one)", True),
    ("relax", "split impulses undo overlaps at a bounded speed (pgs.relax_islands; the direct islands' push "
              "island_kernel.push_eliminated, the joints' rows held; contact_tuning). The iterative islands' "
              "stages run as two compiled calls (iterative_kernel), the direct islands' as one "
              "(coupled_kernel.picked). A ragdoll's sub-steps run from the integrator to here, iterative islands "
              "and motors included, all of a frame's in one compiled call (jointed_frame.sub_steps; a call each "
              "where a force comes between them); a jointed world without limits or a floor (a hanging chain) "
              "from the integrator to the pairs, and its motors where nothing is near (jointed_step.sub_step), "
              "the rest only where something is near", True),
    ("sleep", "marked islands with a jointed body split (islands.split_marked); islands (contacts, "
              "joined by joints, springs and motors: sleep.links) still for a second (sleep.frames_for) sleep "
              "whole, a marked one split first, an island with a motor never (sleep.after_frame); with sleep "
              "off, every marked island split (islands.split_all)", False),
    ("check", "the first body gone non-finite stops the run", False),
)


def describe(substeps: int) -> list[str]:
    """The stages as numbered lines (`engine plugins SCENE` prints them under the schedule)."""
    return [f"{k}. {name}{f' (x{substeps})' if per else ''}: {what}"
            for k, (name, what, per) in enumerate(STAGES, 1)]


def frame(w, dt: float, substeps: int = 1, forces=None) -> int | None:
    """Advance world `w` by dt in `substeps` equal steps; `forces()` runs before each
    (it may set w.params.extra_force / extra_torque). Returns the index of the first body
    gone non-finite, or None (a speed whose square overflows counts too). The stages' own
    bookkeeping is kept to what they need: the sweep's start poses only where there are
    shapes, the island splits only where an island is marked (np.count_nonzero: a tenth
    of ndarray.any's cost at a chain's size); this module is imported only by a World
    stepping or describing its stages, so its compiled stages are imported with it."""
    settle(w)   # joints added since the last frame: the velocities onto them (add_joint's catch)
    b = w.bodies
    if w.sleep is not None:
        sleep.before_frame(w.sleep, b, w.colliders, dt)
        if len(b) and not np.count_nonzero(b.inv_mass):
            _idle(w)
            return None
    _substeps(w, dt / substeps, substeps, forces, awake.view(w))
    w.params.extra_force = w.params.extra_torque = None
    _split_islands(w, dt)
    bad = finite.first_non_finite(b.x, b.v, b.w, b.q) if len(b) else -1
    return None if bad < 0 else int(bad)


def _substeps(w, h: float, substeps: int, forces, live: awake.Awake) -> None:
    """The stages from forces to relax, `substeps` times, on the joints and limits `live`:
    a ragdoll's as many at a time as its compiled call takes (its motors inside it;
    all where no force comes between them, `_many_calls`), a hanging chain's a call each
    (`_one_call`)."""
    b = w.bodies
    shapes = w.colliders is not None and len(b) > 0
    one_call = shapes and w.integrator is integrators.rattle and len(live.joints.kind) > 0   # a jointed world's
    frame: dict = {}   # the one call's arguments that stay put over this frame's sub-steps
    motors = len(w.motors) > 0
    with np.errstate(all="ignore"):  # a body gone non-finite is reported by index
        s = 0
        while s < substeps:
            if forces is not None:
                forces()
            if one_call:
                done = _many_calls(w, h, live, frame, 1 if forces is not None else substeps - s)
                if done is None and _one_call(w, h, live):
                    done = 1
                if done:
                    s += done
                    continue
            if shapes:
                x0, q0 = b.x.copy(), b.q.copy()
            w.integrator(b, live.joints, w.params, h)
            if shapes:
                ccd.sweep(w.colliders, b, x0, q0, h, w.jointed)
                contacts_and_joints(w, h, live)
            elif motors:
                motor_step.drive(w, h, live.joints)
            s += 1


def _one_call(w, h: float, live: awake.Awake) -> bool:
    """A jointed world's sub-step without limits or a floor (a hanging chain) from the
    integrator to the broadphase in one compiled call (engine.physics.jointed_step.sub_step:
    nothing near, nothing more to do; the same kernels in the same order as the stages),
    the rest (a fast body's sweep, contacts where bodies are near) as the stages do it
    (`_after`). False where the stages are to run instead (it does not fit; a split
    step remembered, or SHAKE failing now: integrators.rattle splits it), with no state
    changed that they read (the joints' kept factorisation, a cache keyed by the
    configuration, may have been made again)."""
    from engine.physics import jointed_step

    b, c, j = w.bodies, w.colliders, live.joints
    limits = [live.limits, live.cones]
    if integrators.split_level(j) or (broad := contacts.apart_args(c, b, limits)) is None:
        return False
    js, rattle, fast, near = _call_args(w, h, live)
    motors = len(w.motors) > 0
    done, _, outcome, torque = jointed_step.sub_step(rattle, fast, near, *broad, motor_step.kernel_args(w.motors),
                                                     motor_step.loads(w))
    js.warn(outcome)
    if done == jointed_step.SPLIT:
        return False
    if motors and done == jointed_step.NOTHING:   # (else the motors come after the contacts, in _after)
        w.motors.torque = torque
    _after(w, h, live, integrators.Reprojection(b, j, w.params), done, None, rattle[-4:])
    return True


def _many_calls(w, h: float, live: awake.Awake, frame: dict, count: int) -> int | None:
    """Up to `count` sub-steps of a ragdoll (a jointed world whose contacts' front runs
    compiled: contacts.front_fixed) in one compiled call (engine.physics.jointed_frame.
    sub_steps: RATTLE, the fast tests, the contacts to the direct solve and what contacts.
    finish does after them, the same kernels in the same order as the stages), the one it
    hands back finished by the stages from where it stopped (`_after`); returns the
    sub-steps done (0: SHAKE failed at the first, the stages split it), or None where it
    does not fit (no compiled front, a split remembered or just found, a box among the
    pairs). The motors run inside the call, in each sub-step's direct solve or after it.
    `frame`: the call's arguments that stay put over the frame's sub-steps, made at its
    first."""
    if ("split" in frame or frame.get("front", ()) is None or no_limits([live.limits, live.cones])
            or integrators.split_level(live.joints)):
        return None   # (no limits: contacts.front_fixed's None, found before it; a hanging chain asks every sub-step)
    from engine.physics import jointed_frame, jointed_step

    b, c, j = w.bodies, w.colliders, live.joints
    reproject = integrators.Reprojection(b, j, w.params)
    if "front" not in frame:
        frame["front"] = contacts.front_fixed(c, b, h, [live.limits, live.cones], live.jointed, j, w.params.gravity,
                                              reproject, jointed_frame.sub_steps)
    carried = None if frame["front"] is None else contacts.carried(c)
    if carried is None:
        return None
    js, rattle, fast, near = _call_args(w, h, live)
    if "motors" not in frame:
        frame["motors"] = motor_step.kernel_args(w.motors)
    done, last, outcome, out, start, new, kept, replaced, warm, con, torque, rows = jointed_frame.sub_steps(
        count, rattle, fast, near, frame["front"], carried[0], contacts.iterative_fixed(c, b, h, w.params.gravity),
        carried[1], frame["motors"], motor_step.loads(w))
    js.warn(outcome)
    if len(w.motors):   # (where the stages finish a sub-step handed back, their motors set it again)
        w.motors.torque = torque
    if done:
        integrators.count_step(j, done)
        contacts.carry(c, kept, replaced, warm, con)
    if done == count:
        b.x, b.q, b.v, b.w = new
        return count
    b.x, b.q, b.v, b.w = start
    if last == jointed_step.SPLIT:   # the stages split that sub-step (and remember it) without a second try here
        frame["split"] = True
        return done
    _after(w, h, live, reproject, last, out, new, rows)
    return done + 1


def _call_args(w, h: float, live: awake.Awake) -> tuple:
    """A one-call sub-step's joints' solver and its kernels' RATTLE, fast-body and
    near-test arguments from the bodies' state."""
    b, j, p = w.bodies, live.joints, w.params
    js = JointSolver.of(j, len(b))
    rattle = js.step_args(b, p, integrators.split_of(b, j), h, True)
    x, q, _, wv = rattle[-4:]
    c = w.colliders
    fast = ccd.fast_args(c, b.inv_mass, x, b.x, q, b.q, wv, h, ccd.turning_mask(len(b), b.q, w.jointed))
    return js, rattle, fast, ccd.near_args(c)


def _after(w, h: float, live: awake.Awake, reproject, done: int, out, new: tuple, rows=None) -> None:
    """A one-call sub-step past RATTLE (outcome `done`: jointed_step's FAST, SOLVED,
    NOTHING or PAIRS; `out`: jointed_contacts' results where SOLVED, with the motors'
    `rows` (motor_kernel.prepared's) it was solved with) with the new state `new`:
    counted, the state taken, and what the call left done as the stages do it (the
    motors after the contacts; where NOTHING, the call drove them)."""
    from engine.physics import jointed_step

    b, c, j = w.bodies, w.colliders, live.joints
    integrators.count_step(j)
    x0, q0 = b.x, b.q
    b.x, b.q, b.v, b.w = new
    if done == jointed_step.FAST:
        ccd.sweep(c, b, x0, q0, h, w.jointed)
        contacts_and_joints(w, h, live)
    elif done == jointed_step.SOLVED:   # the direct solve done, the iterative islands left
        motors = motor_step.MotorRows.of(rows) if len(w.motors) else None
        found = contacts.front_results(c, out, reproject, motors)
        contacts.finish(c, b, h, [live.limits, live.cones], live.jointed, reproject, j, w.params.gravity, found,
                        motors)
        motor_step.rest(w, motors)
    elif done == jointed_step.NOTHING:
        contacts.nothing_near(c, b)
    else:   # PAIRS: bodies may touch
        contacts_and_joints(w, h, live)


def _idle(w) -> None:
    """A frame with every body asleep or fixed (no body a force, joint or contact could
    move): nothing is stepped, and what the stages would have left is set directly: no
    velocities (the integrator's for a held body), no contacts (two held bodies never
    touch anew), the sleepers' still counts kept."""
    b, c = w.bodies, w.colliders
    b.v, b.w = np.zeros_like(b.v), np.zeros_like(b.w)
    w.params.extra_force = w.params.extra_torque = None
    if c is not None:
        c.cache.pop("contacts", None)
        c.cache.pop("warm", None)


def _split_islands(w, dt: float) -> None:
    """The sleep stage: with sleep off every marked island split (nothing else would split
    one); else the marked islands with a jointed body (an island with one is solved
    exactly: kept to what touches the joints now), then sleep."""
    isl = None if w.colliders is None else w.colliders.islands
    if w.sleep is None:
        if isl is not None:
            islands.split_all(isl)
        return
    if isl is not None and np.count_nonzero(isl.split) and np.count_nonzero(w.jointed):
        islands.split_marked(isl, w.jointed)
    sleep.after_frame(w.sleep, w.bodies, isl, sleep.links(w), sleep.frames_for(dt))


def contacts_and_joints(w, h: float, live: awake.Awake) -> None:
    """Contacts and limits after the joints, the islands that touch jointed bodies solved
    with their joints and motors in one system (see engine.physics.contacts.solve), the
    motors none took after them; `live`: the frame's joints and limits with a body awake
    and the bodies whose islands are solved directly (awake.view)."""
    b, j = w.bodies, live.joints
    motors = motor_step.prepare(w, h, j)
    contacts.solve(w.colliders, b, h, [live.limits, live.cones], live.jointed,
                   integrators.Reprojection(b, j, w.params), j, gravity=w.params.gravity, motors=motors)
    motor_step.rest(w, motors)
