"""The solvers by name, one signature: solve(chain, target, passes, damping, tolerance)."""

from engine.animation.ik import ccd, dls, fabrik

SOLVERS = {"ccd": ccd.solve, "fabrik": fabrik.solve, "dls": dls.solve}
