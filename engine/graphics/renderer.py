"""The renderer: one frame is floor, grid, lit shapes, plugins' drawing, debug lines,
transparent things back to front, then the F1 overlay. Screenshots read the frame back."""

from __future__ import annotations

import ctypes
from collections.abc import Callable

import numpy as np
from pyglet import gl

from engine.components import Material, Shape, Transform
from engine.core import camera as cam_math
from engine.graphics import primitives
from engine.graphics.debug_lines import DebugLines
from engine.graphics.gpu_mesh import DRAW_CALLS, GpuMesh
from engine.graphics.shaders import program
from engine.math.mat import to_gl

FLOOR_COLOR = (0.80, 0.80, 0.78)
SHADOW_ALPHA = 0.28
LIGHT_DIR = np.array([0.45, 0.8, 0.35]) / np.linalg.norm([0.45, 0.8, 0.35])


def _shadow_projection(light: np.ndarray, height: float = 0.001) -> np.ndarray:
    """Projects points along the light direction onto the plane y = height."""
    m = np.eye(4)
    m[0, 1] = -light[0] / light[1]
    m[2, 1] = -light[2] / light[1]
    m[1, 1] = 0.0
    m[1, 3] = height
    return m


SHADOW_PROJECTION = _shadow_projection(LIGHT_DIR)


class Renderer:
    """Draws an App's world into the current GL context."""

    def __init__(self, window, settings):
        self.window = window
        self.settings = settings
        self.lit = program("lit")
        self.line = program("line")
        self._shape_meshes: dict[tuple, GpuMesh] = {}
        gp, gc = primitives.floor_grid(settings.grid_size, settings.grid_step)
        self.grid = GpuMesh({"position": gp, "color": gc}, None, gl.GL_LINES)
        s = settings.grid_size / 2
        floor_p = np.array([[-s, 0, -s], [-s, 0, s], [s, 0, s], [s, 0, -s]]) - [0, 0.002, 0]
        floor_c = np.tile(FLOOR_COLOR, (4, 1))  # lit on the CPU: the floor is flat
        self.floor = GpuMesh({"position": floor_p, "color": floor_c},
                             np.array([0, 1, 2, 0, 2, 3]))
        self.dyn_lines = GpuMesh({"position": np.zeros((0, 3)),
                                             "color": np.zeros((0, 3))}, None, gl.GL_LINES,
                                 dynamic=True)
        self.dyn_points = GpuMesh({"position": np.zeros((0, 3)),
                                              "color": np.zeros((0, 3))}, None, gl.GL_POINTS,
                                  dynamic=True)
        self.debug = DebugLines()
        self.show_overlay = False
        self._label = None
        self._transparent: list[tuple[float, Callable[[], None]]] = []
        self.view_proj = np.eye(4)
        self.eye = np.zeros(3)
        self.draw_calls = 0   # the last frame's (metric draw_calls)
        gl.glEnable(gl.GL_PROGRAM_POINT_SIZE)

    # -- frame -----------------------------------------------------------------
    def size(self) -> tuple[int, int]:
        return self.window.get_framebuffer_size()

    def begin(self, cam) -> None:
        w, h = self.size()
        gl.glViewport(0, 0, w, h)
        bg = self.settings.background
        gl.glClearColor(float(bg[0]), float(bg[1]), float(bg[2]), 1.0)
        gl.glClear(gl.GL_COLOR_BUFFER_BIT | gl.GL_DEPTH_BUFFER_BIT | gl.GL_STENCIL_BUFFER_BIT)
        gl.glEnable(gl.GL_DEPTH_TEST)
        gl.glDepthMask(gl.GL_TRUE)
        gl.glDisable(gl.GL_BLEND)
        gl.glDisable(gl.GL_CULL_FACE)
        self.view_proj = cam_math.projection_matrix(cam, w, h) @ cam_math.view_matrix(cam)
        self.eye = cam_math.eye(cam)
        self.fade_center = cam.target
        self._transparent.clear()
        self.debug.clear()

    def render(self, app) -> None:
        """Draw the whole frame of `app` (called once per rendered frame)."""
        DRAW_CALLS[0] = 0
        self.begin(app.camera)
        if self.settings.grid:
            self.draw_floor()
        shapes = []
        for entity, tr, shape in app.world.query(Transform, Shape):
            mat = app.world.try_get(entity, Material) or Material()
            shapes.append((self.shape_mesh(shape), tr.matrix(), mat))
        if self.settings.grid:
            self.begin_shadows()
            for mesh, model, _ in shapes:
                self.use_lit(model, (0, 0, 0), SHADOW_ALPHA, False, shadow=True)
                mesh.draw()
            self.end_shadows()
        for mesh, model, mat in shapes:
            self.draw_mesh(mesh, model, mat.color, mat.opacity, mat.highlight)
        app.plugins.call("draw", app=app, renderer=self)
        app.plugins.call("debug_draw", app=app, lines=self.debug)
        self.flush_debug(on_top=False)
        self.flush_transparent()
        self.flush_debug(on_top=True)
        if self.show_overlay:
            self.draw_overlay(app.counters.text())
        self.draw_calls = DRAW_CALLS[0]

    # -- pieces ----------------------------------------------------------------
    def shape_mesh(self, shape: Shape) -> GpuMesh:
        key = (shape.kind, tuple(np.round(shape.size, 6)), round(shape.radius, 6),
               round(shape.height, 6))
        mesh = self._shape_meshes.get(key)
        if mesh is None:
            if shape.kind == "box":
                p, n, i = primitives.box(shape.size)
            elif shape.kind == "sphere":
                p, n, i = primitives.sphere(shape.radius)
            else:
                p, n, i = primitives.capsule(shape.radius, shape.height)
            mesh = GpuMesh({"position": p, "normal": n}, i)
            self._shape_meshes[key] = mesh
        return mesh

    def use_lit(self, model: np.ndarray, color, opacity: float, highlight: bool, prog=None,
                shadow: bool = False):
        """Bind a lit program (the plain one unless given) with this draw's uniforms;
        `shadow` flattens the geometry onto the floor along the light, drawn dark."""
        prog = prog or self.lit
        prog.use()
        prog["u_model"] = to_gl(model)
        normal = np.linalg.inv(model[:3, :3]).T
        prog["u_normal_matrix"] = tuple(float(x) for x in normal.T.reshape(-1))
        prog["u_view_proj"] = to_gl(self.view_proj @ SHADOW_PROJECTION if shadow
                                    else self.view_proj)
        prog["u_shadow"] = 1.0 if shadow else 0.0
        prog["u_use_texture"] = 0.0
        prog["u_eye"] = tuple(float(x) for x in self.eye)
        prog["u_light_dir"] = tuple(float(x) for x in LIGHT_DIR)
        prog["u_color"] = (float(color[0]), float(color[1]), float(color[2]), float(opacity))
        prog["u_highlight"] = 1.0 if highlight else 0.0
        return prog

    def draw_mesh(self, mesh: GpuMesh, model: np.ndarray, color=(0.8, 0.8, 0.8),
                  opacity: float = 1.0, highlight: bool = False) -> None:
        """A lit mesh; translucent ones wait for the back-to-front pass."""
        def draw() -> None:
            self.use_lit(model, color, opacity, highlight)
            mesh.draw()

        self.submit(draw, opacity, model[:3, 3])

    def submit(self, draw: Callable[[], None], opacity: float, where) -> None:
        """Run `draw` now if opaque, else queue it by distance for the transparent pass."""
        if opacity >= 1.0:
            draw()
        else:
            self._transparent.append((-float(np.linalg.norm(np.asarray(where) - self.eye)), draw))

    def flush_transparent(self) -> None:
        if not self._transparent:
            return
        gl.glEnable(gl.GL_BLEND)
        gl.glBlendFunc(gl.GL_SRC_ALPHA, gl.GL_ONE_MINUS_SRC_ALPHA)
        gl.glDepthMask(gl.GL_FALSE)
        for _, draw in sorted(self._transparent, key=lambda x: x[0]):
            draw()
        gl.glDepthMask(gl.GL_TRUE)
        gl.glDisable(gl.GL_BLEND)
        self._transparent.clear()

    def begin_shadows(self) -> None:
        """Planar shadows: blended, and each floor pixel darkened once (the stencil
        counts), so overlapping triangles do not stack."""
        gl.glEnable(gl.GL_BLEND)
        gl.glBlendFunc(gl.GL_SRC_ALPHA, gl.GL_ONE_MINUS_SRC_ALPHA)
        gl.glDepthMask(gl.GL_FALSE)
        gl.glEnable(gl.GL_STENCIL_TEST)
        gl.glStencilFunc(gl.GL_EQUAL, 0, 0xFF)
        gl.glStencilOp(gl.GL_KEEP, gl.GL_KEEP, gl.GL_INCR)

    def end_shadows(self) -> None:
        gl.glDisable(gl.GL_STENCIL_TEST)
        gl.glDepthMask(gl.GL_TRUE)
        gl.glDisable(gl.GL_BLEND)

    def draw_floor(self) -> None:
        """The floor plane and its grid, fading into the background at the grid's edge."""
        gl.glEnable(gl.GL_BLEND)
        gl.glBlendFunc(gl.GL_SRC_ALPHA, gl.GL_ONE_MINUS_SRC_ALPHA)
        gl.glEnable(gl.GL_POLYGON_OFFSET_FILL)
        gl.glPolygonOffset(1.0, 1.0)
        self.use_line(fade=self.settings.grid_size / 2)
        self.floor.draw()
        gl.glDisable(gl.GL_POLYGON_OFFSET_FILL)
        self.grid.draw()
        gl.glDisable(gl.GL_BLEND)

    def use_line(self, fade: float = 0.0, alpha: float = 1.0, point_size: float = 6.0):
        p = self.line
        p.use()
        p["u_view_proj"] = to_gl(self.view_proj)
        p["u_fade_center"] = tuple(float(x) for x in self.fade_center)
        p["u_fade_radius"] = float(fade)
        p["u_alpha"] = float(alpha)
        p["u_point_size"] = float(point_size)
        return p

    def draw_lines(self, positions: np.ndarray, colors: np.ndarray, on_top: bool = False,
                   points: bool = False, point_size: float = 6.0) -> None:
        """Immediate coloured segments (pairs of positions) or points."""
        if len(positions) == 0:
            return
        mesh = self.dyn_points if points else self.dyn_lines
        mesh.update("position", np.asarray(positions, dtype=np.float32))
        mesh.update("color", np.asarray(colors, dtype=np.float32))
        if on_top:
            gl.glDisable(gl.GL_DEPTH_TEST)
        self.use_line(point_size=point_size)
        mesh.draw()
        if on_top:
            gl.glEnable(gl.GL_DEPTH_TEST)

    def flush_debug(self, on_top: bool) -> None:
        d = self.debug
        if on_top:
            self.draw_lines(np.array(d.on_top_segments), np.array(d.on_top_colors), on_top=True)
            self.draw_lines(np.array(d.points), np.array(d.point_colors), on_top=True,
                            points=True)
        else:
            self.draw_lines(np.array(d.segments), np.array(d.segment_colors))

    def draw_overlay(self, text: str) -> None:
        import pyglet

        w, h = self.window.get_size()
        if self._label is None:
            self._label = pyglet.text.Label("", font_size=11, x=8, anchor_y="top",
                                            color=(20, 20, 20, 255))
        self._label.text = text
        self._label.y = h - 8
        gl.glDisable(gl.GL_DEPTH_TEST)
        gl.glEnable(gl.GL_BLEND)
        gl.glBlendFunc(gl.GL_SRC_ALPHA, gl.GL_ONE_MINUS_SRC_ALPHA)
        self._label.draw()
        gl.glEnable(gl.GL_DEPTH_TEST)

    # -- output ----------------------------------------------------------------
    def read_pixels(self) -> np.ndarray:
        """The current frame as an (h, w, 3) uint8 array, top row first."""
        w, h = self.size()
        buf = (ctypes.c_ubyte * (w * h * 4))()
        gl.glPixelStorei(gl.GL_PACK_ALIGNMENT, 1)
        gl.glReadPixels(0, 0, w, h, gl.GL_RGBA, gl.GL_UNSIGNED_BYTE, buf)
        img = np.frombuffer(buf, dtype=np.uint8).reshape(h, w, 4)
        return img[::-1, :, :3].copy()

    def screenshot(self, path: str) -> None:
        """Write the current frame as a PNG, complete or not at all."""
        import io

        from PIL import Image

        from engine.core.output import write_atomic

        data = io.BytesIO()
        Image.fromarray(self.read_pixels()).save(data, format="PNG")
        write_atomic(path, data.getvalue())

