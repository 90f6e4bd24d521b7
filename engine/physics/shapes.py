"""Shape codes shared by the contact modules: a sphere, a box, a capsule (-1: no shape)."""

SPHERE, BOX, CAPSULE = 0, 1, 2
MARGIN = 1e-3   # metres: shapes closer than this are in contact already (resting ones stay found)
