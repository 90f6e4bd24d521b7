"""The skinning method on the GPU: which vertex shader a skinned primitive is drawn with
(shaders/skinned.vert for linear blend, shaders/skinned_dqs.vert for dual quaternions;
either built for 4 or 8 influences) and the palette each needs in its texture."""

from __future__ import annotations

from engine.animation import dqs
from engine.graphics.shaders import program

EIGHT = ("EIGHT_INFLUENCES",)


def skinned_program(method: str, eight: bool, morph: bool = False):
    """The lit program for a skinned primitive: `method` 'linear' or 'dqs', 4 or 8
    influences, with morph targets (shaders/morph.glsl) or not."""
    defines = (EIGHT if eight else ()) + (("MORPH",) if morph else ())
    return program("skinned_dqs" if method == "dqs" else "skinned", "lit", defines)


def upload_palettes(ch, palettes: list) -> None:
    """Each skin's palette into its texture as the character's `skinning` needs it: dual
    quaternions for 'dqs' (3 texels a joint), else (and where a joint's scale is not
    uniform, after one warning) the matrices."""
    for i, (pal, matrices) in enumerate(zip(palettes, ch.palettes, strict=True)):
        if ch.skinning == "dqs":
            dp = dqs.dual_palette(matrices)
            if dp is not None:
                pal.upload_texels(dp.texels())
                pal.method = "dqs"
                continue
            dqs.warn_fallback(f"{ch.asset.path}: skin {i}")
        pal.upload(matrices)
