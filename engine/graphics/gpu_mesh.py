"""A vertex array on the GPU built from numpy arrays, one buffer per attribute."""

from __future__ import annotations

import ctypes

import numpy as np
from pyglet import gl

_GL_TYPES = {np.dtype(np.float32): gl.GL_FLOAT, np.dtype(np.uint16): gl.GL_UNSIGNED_SHORT,
             np.dtype(np.uint32): gl.GL_UNSIGNED_INT, np.dtype(np.uint8): gl.GL_UNSIGNED_BYTE,
             np.dtype(np.int32): gl.GL_INT}
# Fixed attribute locations shared by every shader (`layout(location = N)` in shaders/).
LOCATIONS = {"position": 0, "normal": 1, "color": 2, "uv": 3, "joints": 4, "weights": 5, "joints1": 6,
             "weights1": 7}
INTEGER_TYPES = (np.dtype(np.uint16), np.dtype(np.uint32), np.dtype(np.uint8), np.dtype(np.int32))
DRAW_CALLS = [0]  # draw calls issued so far; the renderer reads it per frame (metric draw_calls)


class GpuMesh:
    """Attributes by name (at the fixed LOCATIONS) and optional indices.

    `update(name, array)` re-uploads one attribute (dynamic data such as debug lines)."""

    def __init__(self, attributes: dict[str, np.ndarray], indices: np.ndarray | None,
                 mode: int = gl.GL_TRIANGLES, dynamic: bool = False):
        self.mode = mode
        self.usage = gl.GL_DYNAMIC_DRAW if dynamic else gl.GL_STATIC_DRAW
        self.vao = gl.GLuint()
        gl.glGenVertexArrays(1, ctypes.byref(self.vao))
        gl.glBindVertexArray(self.vao)
        self.buffers: dict[str, gl.GLuint] = {}
        self.count = 0
        for name, array in attributes.items():
            buf = gl.GLuint()
            gl.glGenBuffers(1, ctypes.byref(buf))
            self.buffers[name] = buf
            self._upload(buf, array)
            loc = LOCATIONS[name]
            a = np.asarray(array)
            comps = 1 if a.ndim == 1 else a.shape[1]
            gl.glEnableVertexAttribArray(loc)
            if a.dtype in INTEGER_TYPES:
                gl.glVertexAttribIPointer(loc, comps, _GL_TYPES[a.dtype], 0, None)
            else:
                gl.glVertexAttribPointer(loc, comps, gl.GL_FLOAT, gl.GL_FALSE, 0, None)
            self.count = len(a)
        self.index_type = None
        if indices is not None:
            idx = np.ascontiguousarray(indices, dtype=np.uint32).reshape(-1)
            self.ebo = gl.GLuint()
            gl.glGenBuffers(1, ctypes.byref(self.ebo))
            gl.glBindBuffer(gl.GL_ELEMENT_ARRAY_BUFFER, self.ebo)
            gl.glBufferData(gl.GL_ELEMENT_ARRAY_BUFFER, idx.nbytes, idx.ctypes.data, self.usage)
            self.index_type = gl.GL_UNSIGNED_INT
            self.count = len(idx)
        gl.glBindVertexArray(0)

    def _upload(self, buf, array: np.ndarray) -> None:
        a = np.ascontiguousarray(array)
        if a.dtype not in INTEGER_TYPES:
            a = a.astype(np.float32, copy=False)
        gl.glBindBuffer(gl.GL_ARRAY_BUFFER, buf)
        gl.glBufferData(gl.GL_ARRAY_BUFFER, a.nbytes, a.ctypes.data if a.size else None,
                        self.usage)

    def update(self, name: str, array: np.ndarray) -> None:
        if name in self.buffers:
            self._upload(self.buffers[name], array)
            self.count = len(array)

    def draw(self, count: int | None = None, instances: int = 0) -> None:
        """Draw the mesh (the first `count` elements), `instances` times if given."""
        n = self.count if count is None else count
        if n == 0:
            return
        DRAW_CALLS[0] += 1
        gl.glBindVertexArray(self.vao)
        if instances:
            gl.glDrawElementsInstanced(self.mode, n, self.index_type, None, instances)
            gl.glBindVertexArray(0)
            return
        if self.index_type is not None:
            gl.glDrawElements(self.mode, n, self.index_type, None)
        else:
            gl.glDrawArrays(self.mode, 0, n)
        gl.glBindVertexArray(0)

    def release(self) -> None:
        """Delete the vertex array and its buffers (the mesh cannot draw afterwards)."""
        for buf in self.buffers.values():
            gl.glDeleteBuffers(1, ctypes.byref(buf))
        if self.index_type is not None:
            gl.glDeleteBuffers(1, ctypes.byref(self.ebo))
        gl.glDeleteVertexArrays(1, ctypes.byref(self.vao))
        self.buffers, self.count = {}, 0
