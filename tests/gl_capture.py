"""Running a vertex shader on the GL with transform feedback (for the GPU-vs-CPU tests,
inside their headless subprocess; importing it makes pyglet headless): link a program
that records `v_world`, draw a GpuMesh of points through it, read the positions back."""

from __future__ import annotations

import ctypes

import numpy as np
import pyglet

pyglet.options.headless = True
pyglet.options.shadow_window = False

from pyglet import gl  # noqa: E402  (after the headless options)

FRAGMENT = "#version 330 core\nout vec4 c; void main() { c = vec4(1.0); }"


def headless_context():
    """A hidden 32 x 32 window: the GL context the shaders run in (keep it referenced)."""
    import pyglet.window

    return pyglet.window.Window(32, 32, visible=False)


def _shader(kind, text: str):
    sh = gl.glCreateShader(kind)
    buf = ctypes.create_string_buffer(text.encode())
    ptr = ctypes.cast(ctypes.pointer(ctypes.pointer(buf)), ctypes.POINTER(ctypes.POINTER(gl.GLchar)))
    gl.glShaderSource(sh, 1, ptr, None)
    gl.glCompileShader(sh)
    return sh


def feedback_program(vertex_source: str):
    """A linked, bound program capturing the vertex shader's `v_world`."""
    prog = gl.glCreateProgram()
    gl.glAttachShader(prog, _shader(gl.GL_VERTEX_SHADER, vertex_source))
    gl.glAttachShader(prog, _shader(gl.GL_FRAGMENT_SHADER, FRAGMENT))
    name = ctypes.create_string_buffer(b"v_world")
    names = (ctypes.POINTER(gl.GLchar) * 1)(ctypes.cast(name, ctypes.POINTER(gl.GLchar)))
    gl.glTransformFeedbackVaryings(prog, 1, names, gl.GL_INTERLEAVED_ATTRIBS)
    gl.glLinkProgram(prog)
    ok = gl.GLint()
    gl.glGetProgramiv(prog, gl.GL_LINK_STATUS, ctypes.byref(ok))
    assert ok.value, "link failed"
    gl.glUseProgram(prog)
    return prog


def capture(mesh, n: int) -> np.ndarray:
    """(n, 3) `v_world` of the n points of `mesh` (a GL_POINTS GpuMesh) as drawn now."""
    out = gl.GLuint()
    gl.glGenBuffers(1, ctypes.byref(out))
    gl.glBindBuffer(gl.GL_TRANSFORM_FEEDBACK_BUFFER, out)
    gl.glBufferData(gl.GL_TRANSFORM_FEEDBACK_BUFFER, n * 12, None, gl.GL_STATIC_READ)
    gl.glBindBufferBase(gl.GL_TRANSFORM_FEEDBACK_BUFFER, 0, out)
    gl.glEnable(gl.GL_RASTERIZER_DISCARD)
    gl.glBeginTransformFeedback(gl.GL_POINTS)
    mesh.draw()
    gl.glEndTransformFeedback()
    gl.glDisable(gl.GL_RASTERIZER_DISCARD)
    res = (ctypes.c_float * (n * 3))()
    gl.glGetBufferSubData(gl.GL_TRANSFORM_FEEDBACK_BUFFER, 0, n * 12, res)
    return np.frombuffer(res, dtype=np.float32).reshape(n, 3).copy()
