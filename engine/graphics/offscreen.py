"""Offscreen rendering for the library: one hidden EGL context per process (the engine's
shader and model caches assume a single context) and framebuffers of any size in it.

    target = Offscreen(640, 360, samples=4)
    renderer = Renderer(target, settings)   # a target stands in for a window
    target.begin(); renderer.render(app); pixels = target.read(renderer)

`engine run --headless` draws the same way, so its screenshots are what the library's
`Sim.render` returns, pixel for pixel.
"""

from __future__ import annotations

import ctypes

import numpy as np

_CONTEXT = None  # the hidden window that owns the process's GL context


def context():
    """The process's hidden GL context (a 16x16 EGL pbuffer), made on first use."""
    global _CONTEXT
    if _CONTEXT is None:
        from engine.graphics.context import open_window

        _CONTEXT = open_window(16, 16, "engine", headless=True, samples=0)
    _CONTEXT.switch_to()
    return _CONTEXT


class Offscreen:
    """In the current GL context, a framebuffer of (width, height) pixels with `samples`x multisampling, resolved into
    a plain one for reading back. Has the two size methods the Renderer asks a window for."""

    def __init__(self, width: int, height: int, samples: int = 0):
        from pyglet import gl

        self.width, self.height = int(width), int(height)
        max_samples = gl.GLint()
        gl.glGetIntegerv(gl.GL_MAX_SAMPLES, ctypes.byref(max_samples))
        self.samples = min(int(samples), int(max_samples.value))
        self._rbos: list[gl.GLuint] = []
        self.draw_fbo = self._framebuffer(self.samples)
        self.read_fbo = self._framebuffer(0) if self.samples else self.draw_fbo

    def _framebuffer(self, samples: int):
        from pyglet import gl

        fbo = gl.GLuint()
        gl.glGenFramebuffers(1, ctypes.byref(fbo))
        gl.glBindFramebuffer(gl.GL_FRAMEBUFFER, fbo)
        for fmt, attachment in ((gl.GL_RGBA8, gl.GL_COLOR_ATTACHMENT0),
                                (gl.GL_DEPTH24_STENCIL8, gl.GL_DEPTH_STENCIL_ATTACHMENT)):
            rbo = gl.GLuint()
            gl.glGenRenderbuffers(1, ctypes.byref(rbo))
            gl.glBindRenderbuffer(gl.GL_RENDERBUFFER, rbo)
            gl.glRenderbufferStorageMultisample(gl.GL_RENDERBUFFER, samples, fmt, self.width, self.height)
            gl.glFramebufferRenderbuffer(gl.GL_FRAMEBUFFER, attachment, gl.GL_RENDERBUFFER, rbo)
            self._rbos.append(rbo)
        status = gl.glCheckFramebufferStatus(gl.GL_FRAMEBUFFER)
        if status != gl.GL_FRAMEBUFFER_COMPLETE:
            raise RuntimeError(f"offscreen framebuffer incomplete (status 0x{status:x})")
        return fbo

    # the window interface the Renderer uses
    def get_framebuffer_size(self) -> tuple[int, int]:
        return self.width, self.height

    def get_size(self) -> tuple[int, int]:
        return self.width, self.height

    def begin(self) -> None:
        """Make this the framebuffer that draws go to (and, in the hidden context, size
        pyglet's 2D projection to it, so the F1 overlay's text lands where it should)."""
        from pyglet import gl

        gl.glBindFramebuffer(gl.GL_FRAMEBUFFER, self.draw_fbo)
        if _CONTEXT is not None and gl.current_context is _CONTEXT.context:
            from pyglet.math import Mat4

            _CONTEXT.projection = Mat4.orthogonal_projection(0, self.width, 0, self.height, -255, 255)

    def finish(self) -> None:
        """Resolve the multisampled frame and bind the result for reading (screenshots,
        `Renderer.read_pixels`)."""
        from pyglet import gl

        if self.samples:
            gl.glBindFramebuffer(gl.GL_READ_FRAMEBUFFER, self.draw_fbo)
            gl.glBindFramebuffer(gl.GL_DRAW_FRAMEBUFFER, self.read_fbo)
            gl.glBlitFramebuffer(0, 0, self.width, self.height, 0, 0, self.width, self.height,
                                 gl.GL_COLOR_BUFFER_BIT, gl.GL_NEAREST)
        gl.glBindFramebuffer(gl.GL_FRAMEBUFFER, self.read_fbo)

    def read(self, renderer) -> np.ndarray:
        """The drawn frame as an (height, width, 3) uint8 array, top row first."""
        self.finish()
        return renderer.read_pixels()

    def delete(self) -> None:
        """Free the framebuffers (the context stays for the next Sim)."""
        from pyglet import gl

        for fbo in {self.draw_fbo.value, self.read_fbo.value}:
            gl.glDeleteFramebuffers(1, ctypes.byref(gl.GLuint(fbo)))
        for rbo in self._rbos:
            gl.glDeleteRenderbuffers(1, ctypes.byref(rbo))
        self._rbos.clear()


def render_into(renderer, target: Offscreen, app) -> np.ndarray:
    """Draw `app` into `target` with a renderer made for a window (video frames of a
    fixed size while the window is resized), then give drawing back to the window."""
    from pyglet import gl

    window = renderer.window
    renderer.window = target
    try:
        gl.glBindFramebuffer(gl.GL_FRAMEBUFFER, target.draw_fbo)
        renderer.render(app)
        return target.read(renderer)
    finally:
        renderer.window = window
        gl.glBindFramebuffer(gl.GL_FRAMEBUFFER, 0)
