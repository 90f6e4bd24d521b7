"""Asset loaders (glTF 2.0, DirectX .x, BVH), the glTF writer, and the procedural character.
`load_model(path)` picks the reader by file extension."""

from __future__ import annotations

from pathlib import Path

from engine.errors import EngineError


def load_model(path: str | Path, scale: float | None = None):
    """Read a .gltf, .glb, .x or .bvh file into a `Model`; bad files raise EngineError.
    `scale` multiplies a BVH file's lengths (CMU files: about 0.056444 m per unit)."""
    p = Path(path)
    ext = p.suffix.lower()
    if scale is not None and ext != ".bvh":
        raise EngineError("a scale applies to .bvh files only", str(path))
    if ext in (".gltf", ".glb"):
        from engine.assets.gltf import load_gltf

        return _composes(load_gltf(p))
    if ext == ".x":
        from engine.assets.directx import load_x

        return _composes(load_x(p))
    if ext == ".bvh":
        from engine.assets.bvh import load_bvh

        return _composes(load_bvh(p, 1.0 if scale is None else scale))
    raise EngineError(f"unknown model format '{ext}' (known: .gltf, .glb, .x, .bvh)", str(path))


def _composes(model):
    """The model, if its rest pose composes to finite world matrices: finite values too
    large to multiply (a scale of 1e308 under another) would pose to infinities."""
    import numpy as np

    from engine.animation.local_to_world import overflowing_node, world_matrices

    sk = model.skeleton
    if len(sk.names):
        with np.errstate(all="ignore"):
            bad = overflowing_node(world_matrices(sk, sk.rest_t, sk.rest_r, sk.rest_s))
        if bad is not None:
            raise EngineError(f"node '{sk.names[bad]}': its rest transform overflows (values too large "
                              f"to compose)", model.path)
    return model
