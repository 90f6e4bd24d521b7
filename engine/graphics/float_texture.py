"""An RGBA32F texture of rows of texels, uploaded whole each frame and read by shaders
with texelFetch (nearest filtering): skin palettes, one row per joint, and the
instanced crowd's rows, one per instance."""

from __future__ import annotations

import ctypes

import numpy as np
from pyglet import gl


class FloatTexture:
    """A (rows, width) RGBA32F texture; storage is remade only when the shape changes."""

    def __init__(self) -> None:
        self.tex = gl.GLuint()
        gl.glGenTextures(1, ctypes.byref(self.tex))
        self.shape = (0, 0)

    def upload_texels(self, texels: np.ndarray) -> None:
        """(rows, width, 4) values: row r's `width` texels in texture row r."""
        data = np.ascontiguousarray(texels, dtype=np.float32)
        rows, width = data.shape[:2]
        gl.glBindTexture(gl.GL_TEXTURE_2D, self.tex)
        if (rows, width) != self.shape:
            gl.glTexImage2D(gl.GL_TEXTURE_2D, 0, gl.GL_RGBA32F, width, rows, 0, gl.GL_RGBA, gl.GL_FLOAT,
                            data.ctypes.data)
            for p in (gl.GL_TEXTURE_MIN_FILTER, gl.GL_TEXTURE_MAG_FILTER):
                gl.glTexParameteri(gl.GL_TEXTURE_2D, p, gl.GL_NEAREST)
            self.shape = (rows, width)
        else:
            gl.glTexSubImage2D(gl.GL_TEXTURE_2D, 0, 0, 0, width, rows, gl.GL_RGBA, gl.GL_FLOAT,
                               data.ctypes.data)

    def bind(self, unit: int) -> None:
        gl.glActiveTexture(gl.GL_TEXTURE0 + unit)
        gl.glBindTexture(gl.GL_TEXTURE_2D, self.tex)

    def release(self) -> None:
        gl.glDeleteTextures(1, ctypes.byref(self.tex))
