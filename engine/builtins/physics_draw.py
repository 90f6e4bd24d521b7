"""Physics for people: `engine plot`'s energy and joint-gap figure, and the debug lines of
rods, springs and the mouse spring. The hooks are registered with engine.builtins.physics,
which imports them."""

from __future__ import annotations

import numpy as np

from engine.physics import constraints as cons
from engine.plugins import hookimpl


@hookimpl
def plot(app, history, figure):
    """`engine plot`: the energies and the total's drift, and the largest joint gap."""
    from engine.builtins.physics import PhysicsState

    if app.resources.get(PhysicsState) is None or figure.axes:
        return None
    t = np.array([h["t"] for h in history])
    ke = np.array([h["metrics"]["kinetic_energy"] for h in history])
    pe = np.array([h["metrics"]["potential_energy"] for h in history])
    gap = np.array([h["metrics"]["constraint_error"] for h in history])
    total = ke + pe
    ax = figure.add_subplot(1, 3, 1)
    ax.plot(t, ke, label="kinetic")
    ax.plot(t, pe - pe.min(), label="potential (above its lowest)")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("J")
    ax.set_title("energies")
    ax.legend(fontsize=8)
    ax2 = figure.add_subplot(1, 3, 2)
    swing = max(float(np.ptp(ke)), 1e-12)
    ax2.plot(t, (total - total[0]) / swing)
    ax2.set_xlabel("t (s)")
    ax2.set_title("total energy change / kinetic range")
    ax3 = figure.add_subplot(1, 3, 3)
    ax3.semilogy(t, np.maximum(gap, 1e-17))
    ax3.set_xlabel("t (s)")
    ax3.set_ylabel("m")
    ax3.set_title("largest joint gap")
    return True


@hookimpl
def debug_draw(app, lines):
    """Rods (distance joints) and springs as lines between their anchors."""
    from engine.builtins.physics import PhysicsState, RigidBody
    from engine.builtins.picking import PickState

    ps = app.resources.get(PhysicsState)
    if ps is None:
        return
    if len(ps.joints.kind):
        pa, _, pb, _ = cons.anchors(ps.joints, ps.bodies.x, ps.bodies.q)
        for k in np.flatnonzero(ps.joints.kind == cons.DISTANCE):  # (a hinge's align half has no anchors)
            lines.line(pa[k], pb[k], (0.25, 0.25, 0.3))
    if ps.params.springs is not None:
        from engine.physics.springs import ends

        pa, _, pb, _ = ends(ps.params.springs, ps.bodies.x, ps.bodies.q)
        for p, q in zip(pa, pb, strict=True):
            lines.line(p, q, (0.2, 0.6, 0.3))
    st = app.resources.get(PickState)
    if st is not None and st.entity is not None and st.drag_point is not None:
        rb = app.world.try_get(st.entity, RigidBody)
        if rb is not None and rb.index >= 0:
            from engine.math.quat import rotate

            grab = ps.bodies.x[rb.index] + rotate(ps.bodies.q[rb.index], st.local_grab)
            lines.line(grab, st.drag_point, (1.0, 0.9, 0.2), on_top=True)
