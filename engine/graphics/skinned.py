"""Drawing one character: skinned primitives through shaders/skinned.vert (palette in a
float texture; shaders/skinned_dqs.vert for `skinning: dqs`, see skinned_dqs.py) and their
planar shadows, opaque (skin) or transparent (skin+bones). The GPU buffers are resources
of the character's pool, made on first draw, freed with it."""

from __future__ import annotations

import ctypes

import numpy as np
from pyglet import gl

from engine.animation.influences import gpu_influences
from engine.graphics.float_texture import FloatTexture
from engine.graphics.gpu_mesh import GpuMesh
from engine.graphics.morph_gpu import MorphTexture, bind_morphs
from engine.graphics.shaders import program
from engine.graphics.skinned_dqs import skinned_program, upload_palettes

SKIN_ALPHA = 0.35


class _Palette(FloatTexture):
    """One skin's palette in a W x J RGBA32F texture: linear blend's matrices (W = 4, row
    j = matrix j, column-major) or, from engine/graphics/skinned_dqs.py, dual quaternions
    (W = 3); `method` says which it holds now."""

    def __init__(self) -> None:
        super().__init__()
        self.method = "linear"

    def upload(self, matrices: np.ndarray) -> None:
        self.upload_texels(matrices.transpose(0, 2, 1))  # column-major
        self.method = "linear"


def _texture(image: np.ndarray) -> gl.GLuint:
    tex = gl.GLuint()
    gl.glGenTextures(1, ctypes.byref(tex))
    gl.glBindTexture(gl.GL_TEXTURE_2D, tex)
    data = np.ascontiguousarray(image, dtype=np.uint8)
    gl.glTexImage2D(gl.GL_TEXTURE_2D, 0, gl.GL_RGBA8, data.shape[1], data.shape[0], 0, gl.GL_RGBA,
                    gl.GL_UNSIGNED_BYTE, data.ctypes.data)
    gl.glGenerateMipmap(gl.GL_TEXTURE_2D)
    gl.glTexParameteri(gl.GL_TEXTURE_2D, gl.GL_TEXTURE_MIN_FILTER, gl.GL_LINEAR_MIPMAP_LINEAR)
    gl.glTexParameteri(gl.GL_TEXTURE_2D, gl.GL_TEXTURE_MAG_FILTER, gl.GL_LINEAR)
    return tex


class GpuModel:
    """A pool's model on the GPU: (mesh, primitive, texture) per primitive, one palette
    texture per skin and a morph-target texture per morphed primitive (`morphs[i]`, None
    for the others); `release()` frees them (the pool calls it)."""

    def __init__(self, asset) -> None:
        self.entries = []
        for prim in asset.primitives:
            attrs = {"position": prim.positions, "normal": prim.normals}
            if prim.uvs is not None:
                attrs["uv"] = prim.uvs
            if prim.joints is not None:
                attrs.update(gpu_influences(prim.joints, prim.weights))
            tex = _texture(prim.texture) if prim.texture is not None and prim.uvs is not None else None
            self.entries.append((GpuMesh(attrs, prim.indices), prim, tex))
        self.palettes = [_Palette() for _ in asset.skins]
        self.morphs = [MorphTexture(p.morph_positions, p.morph_normals) if p.morph_positions is not None
                       else None for p in asset.primitives]

    @property
    def eight_influences(self) -> bool:
        """Whether a primitive carries a second set of 4 influences (the instanced shader
        reads only the first)."""
        return any("joints1" in mesh.buffers for mesh, _, _ in self.entries)

    def release(self) -> None:
        if gl.current_context is None:  # the window (and with it every GL object) is gone
            self.entries, self.palettes, self.morphs = [], [], []
            return
        for mesh, _, tex in self.entries:
            mesh.release()
            if tex is not None:
                gl.glDeleteTextures(1, ctypes.byref(tex))
        for tex in [*self.palettes, *(m for m in self.morphs if m is not None)]:
            tex.release()
        self.entries, self.palettes, self.morphs = [], [], []


def gpu_model(pool) -> GpuModel:
    """The pool's GPU model, made on first use and owned by the pool's resources."""
    res = pool.resources.get(GpuModel)
    if res is None:
        res = pool.resources.insert(GpuModel(pool.asset))
    return res


def draw_character(renderer, pool, ch, model: np.ndarray) -> None:
    """Draw one character's skin in its render mode (shadow included when the floor is on).
    Its palettes are uploaded now; a transparent draw is deferred, and another member of
    the pool may upload in between, so that closure uploads again before it draws."""
    gm = gpu_model(pool)
    entries, palettes = gm.entries, gm.palettes
    morphs = _morphs(pool, ch, gm)
    upload_palettes(ch, palettes)
    if ch.render in ("skin", "skin+bones"):
        opacity = 1.0 if ch.render == "skin" else SKIN_ALPHA
        if renderer.settings.grid:
            renderer.begin_shadows()
            _draw_skin(renderer, entries, palettes, ch, model, 1.0, shadow=True, morphs=morphs)
            renderer.end_shadows()

        def draw() -> None:
            if opacity < 1.0:  # deferred: upload again, then one depth-only pass first, so the
                upload_palettes(ch, palettes)  # skin blends over itself once
                gl.glColorMask(gl.GL_FALSE, gl.GL_FALSE, gl.GL_FALSE, gl.GL_FALSE)
                gl.glDepthMask(gl.GL_TRUE)
                _draw_skin(renderer, entries, palettes, ch, model, opacity, morphs=morphs)
                gl.glColorMask(gl.GL_TRUE, gl.GL_TRUE, gl.GL_TRUE, gl.GL_TRUE)
                gl.glDepthFunc(gl.GL_LEQUAL)
            _draw_skin(renderer, entries, palettes, ch, model, opacity, morphs=morphs)
            gl.glDepthFunc(gl.GL_LESS)

        renderer.submit(draw, opacity, model[:3, 3])


def _morphs(pool, ch, gm: GpuModel) -> list:
    """Per primitive: (texture, weights) to draw it morphed with, or None."""
    from engine.animation.morph_pool import morph_state

    st = morph_state(pool)
    if st is None or not st.weights:
        return [None] * len(gm.entries)
    w = st.weights[ch.index if ch.index >= 0 else 0]
    return [None if tex is None or not np.any(w.get(prim.node, 0)) else (tex, w[prim.node])
            for tex, (_, prim, _) in zip(gm.morphs, gm.entries, strict=True)]


def _draw_skin(renderer, entries, palettes, ch, model, opacity, shadow: bool = False, morphs=None) -> None:
    morphs = morphs or [None] * len(entries)
    for (mesh, prim, tex), morph in zip(entries, morphs, strict=True):
        color = prim.color if ch.tint is None else np.asarray(prim.color[:3]) * ch.tint
        if prim.skin is not None:
            skinned = skinned_program(palettes[prim.skin].method, "joints1" in mesh.buffers, morph is not None)
            prog = renderer.use_lit(model, color, opacity if not shadow else 0.28, False, prog=skinned,
                                    shadow=shadow)
            palettes[prim.skin].bind(1)
            prog["u_palette"] = 1
        else:
            node_m = model @ ch.world[prim.node]
            lit = renderer.lit if morph is None else program("lit", defines=("MORPH",))
            prog = renderer.use_lit(node_m, color, opacity if not shadow else 0.28, False, prog=lit,
                                    shadow=shadow)
        if morph is not None:
            bind_morphs(prog, *morph)
        if tex is not None and not shadow:
            gl.glActiveTexture(gl.GL_TEXTURE0)
            gl.glBindTexture(gl.GL_TEXTURE_2D, tex)
            prog["u_texture"] = 0
            prog["u_use_texture"] = 1.0
        mesh.draw()
        gl.glActiveTexture(gl.GL_TEXTURE0)
