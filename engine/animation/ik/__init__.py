"""Inverse kinematics over a chain of joints: CCD (the seed's solver), FABRIK and damped
least squares, behind one interface (`solve(chain, target, passes)`) and one joint-limit
model (`chain.clamp`)."""
