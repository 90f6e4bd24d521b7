"""What a frame solves: the joints, hinge limits and cone-twist limits with a body that
moves. A joint whose bodies are all held (asleep, fixed, or the world: engine.physics.
sleep) would make a singular block in the joints' system (two fixed bodies) and costs
the RATTLE projection, the motors' projection and a ragdoll's coupled solve their time
for nothing, so while an island sleeps its joints are left out. The view is kept on the
joints (their cache) until another set of bodies sleeps or the joints or limits are
replaced; with nothing jointed asleep it is the World's own objects, so an awake world
steps exactly as with sleep off."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from engine.physics import constraints as cons


@dataclass
class Awake:
    joints: cons.Joints            # the joints with a side that moves
    limits: object | None          # engine.physics.limits.HingeLimits, the same
    cones: object | None           # engine.physics.cone_twist.ConeTwistLimits, the same
    jointed: np.ndarray            # (N,) bool: bodies in those joints, and those a motor drives: the
                                   # bodies whose islands are solved directly (engine.physics.contacts)


def view(w) -> Awake:
    """World `w`'s joints and limits this frame: all of them unless a jointed body sleeps;
    with motors, the bodies they drive among the jointed ones (a motor on two bodies that
    share no joint, World.add_motor, is still solved with their contacts), made once a
    frame."""
    out = _jointed_view(w)
    if not len(w.motors):
        return out
    from engine.physics.motor_step import driven

    return Awake(out.joints, out.limits, out.cones, out.jointed | driven(w))


def _jointed_view(w) -> Awake:
    """`view` before the motors: kept on the joints while the same bodies sleep."""
    s = w.sleep
    if s is None or not np.count_nonzero(s.asleep & w.jointed):
        return Awake(w.joints, w.limits, w.cone_limits, w.jointed)
    key = (s.asleep.tobytes(), w.limits, w.cone_limits)
    kept = w.joints.cache.get("awake")
    if kept is not None and kept[0][0] == key[0] and kept[0][1] is key[1] and kept[0][2] is key[2]:
        return kept[1]
    from engine.physics.sleep import held

    hold = held(s)
    out = Awake(_subset(w.joints, cons.FIELDS, ~(hold[w.joints.a] & hold[w.joints.b]), cons.Joints),
                _limits(w.limits, hold), _limits(w.cone_limits, hold), w.jointed & ~s.asleep)
    if out.joints is not w.joints:   # a jointed world keeps its compiled step for what still moves
        out.joints.cache["compiled"] = True   # (a ball rolling beside a sleeping ragdoll: integrators.rattle)
    w.joints.cache["awake"] = (key, out)
    return out


def _limits(lim, hold: np.ndarray):
    """The limits `lim` (None: none) whose two sides are not both held."""
    if lim is None:
        return None
    return _subset(lim, tuple(type(lim).__dataclass_fields__), ~(hold[lim.a] & hold[lim.b]), type(lim))


def _subset(obj, names: tuple, keep: np.ndarray, cls):
    """A new `cls` of obj's entries `keep`, or obj itself where every entry stays."""
    if keep.all():
        return obj
    return cls(*(getattr(obj, f)[keep] for f in names))
