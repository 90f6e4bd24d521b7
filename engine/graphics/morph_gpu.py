"""Morph targets on the GPU: a primitive's POSITION and NORMAL deltas in one RGBA32F
texture (layout in shaders/morph.glsl) and, each draw, the weights that are not zero as
uniforms (the 32 heaviest when more are). Programs are the lit and skinned ones built
with MORPH."""

from __future__ import annotations

import numpy as np

from engine.graphics.float_texture import FloatTexture

MAX_ACTIVE = 32      # shaders/morph.glsl's uniform arrays
MAX_WIDTH = 2048     # vertices a texture row (well inside GL's 8192+ minimum of drivers)
UNIT = 2             # texture unit (0: base colour, 1: palette)


class MorphTexture(FloatTexture):
    """(2 M rows_per, width) texels: target m's position deltas, then its normal deltas,
    `width` vertices a row."""

    def __init__(self, positions: np.ndarray, normals: np.ndarray) -> None:
        super().__init__()
        m, v = positions.shape[:2]
        self.width = max(1, min(v, MAX_WIDTH))
        self.rows = -(-v // self.width)
        texels = np.zeros((m, 2, self.rows * self.width, 4), dtype=np.float32)
        texels[:, 0, :v, :3] = positions
        texels[:, 1, :v, :3] = normals
        self.upload_texels(texels.reshape(m * 2 * self.rows, self.width, 4))


def bind_morphs(prog, tex: MorphTexture, weights: np.ndarray) -> None:
    """The texture on its unit and the non-zero weights (heaviest first) as uniforms."""
    active = np.flatnonzero(weights)
    active = active[np.argsort(-np.abs(weights[active]), kind="stable")][:MAX_ACTIVE]
    tex.bind(UNIT)
    prog["u_morphs"] = UNIT
    prog["u_morph_count"] = len(active)
    prog["u_morph_width"] = tex.width
    prog["u_morph_rows"] = tex.rows
    index = np.zeros(MAX_ACTIVE, dtype=int)
    w = np.zeros(MAX_ACTIVE)
    index[: len(active)], w[: len(active)] = active, weights[active]
    prog["u_morph_index"] = [int(x) for x in index]
    prog["u_morph_weights"] = [float(x) for x in w]
