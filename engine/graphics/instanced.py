"""Instanced skinning: every opaque member of a pool in one draw call per primitive
(plus one for the shadows). The world-space skin matrices of all visible members and
their tints go in one RGBA32F texture, a row per instance (shaders/skinned_instanced.vert);
members whose skinned bounds lie outside the view are left out of it."""

from __future__ import annotations

import numpy as np
from pyglet import gl

from engine.animation.bounds import member_spheres_of
from engine.graphics.float_texture import FloatTexture
from engine.graphics.renderer import LIGHT_DIR, SHADOW_ALPHA, SHADOW_PROJECTION
from engine.graphics.shaders import program
from engine.graphics.skinned import gpu_model
from engine.math.mat import to_gl


class _Textures:
    """The pool's instance textures, one per skin (a pool resource): (3 J + 1) texels
    wide, one row per drawn instance."""

    resource_name = "instance_textures"

    def __init__(self, count: int) -> None:
        self.items = [FloatTexture() for _ in range(count)]

    def release(self) -> None:
        if gl.current_context is not None:  # else the window took every GL object with it
            for t in self.items:
                t.release()
        self.items = []


def frustum_planes(view_proj: np.ndarray) -> np.ndarray:
    """(6, 4) planes (n, d) of the view volume, n . p + d >= 0 inside (Gribb-Hartmann)."""
    m = view_proj
    planes = np.array([m[3] + m[0], m[3] - m[0], m[3] + m[1], m[3] - m[1], m[3] + m[2], m[3] - m[2]])
    return planes / np.linalg.norm(planes[:, :3], axis=1, keepdims=True)


def visible(view_proj: np.ndarray, centres: np.ndarray, radii: np.ndarray) -> np.ndarray:
    """Which spheres reach into the view volume."""
    planes = frustum_planes(view_proj)
    dist = centres @ planes[:, :3].T + planes[:, 3]
    return np.all(dist >= -radii[:, None], axis=1)


def instance_rows(pool, skin: int, members: np.ndarray, models: np.ndarray, tints: np.ndarray) -> np.ndarray:
    """(b, 3 J + 1, 4) rows for the given members: model * palette, then the tint."""
    rows = pool.palette_rows(skin)[members].astype(np.float64)     # (b, J, 3, 4)
    m = models[members]
    world = np.einsum("bij,bkjl->bkil", m[:, :3, :3], rows)
    world[..., 3] += m[:, None, :3, 3]
    b, j = rows.shape[:2]
    out = np.empty((b, 3 * j + 1, 4), dtype=np.float32)
    out[:, :3 * j] = world.reshape(b, 3 * j, 4)
    out[:, 3 * j, :3], out[:, 3 * j, 3] = tints[members], 1.0
    return out


def draw_instanced(renderer, pool, members: np.ndarray, models: np.ndarray, tints: np.ndarray) -> int:
    """Draw `members` of `pool` (opaque skin) instanced, culled to the view; returns how
    many instances were drawn."""
    centres, radii = member_spheres_of(pool, members, models[members])
    seen = members[visible(renderer.view_proj, centres, radii)]
    if len(seen) == 0:
        return 0
    gm = gpu_model(pool)
    textures = pool.resources.get(_Textures)
    if textures is None:
        textures = pool.resources.insert(_Textures(len(pool.asset.skins)))
    for k, tex in enumerate(textures.items):
        tex.upload_texels(instance_rows(pool, k, seen, models, tints))
    prog = program("skinned_instanced", "lit", ("INSTANCED",))
    if renderer.settings.grid:
        renderer.begin_shadows()
        _draw(renderer, prog, gm, textures, pool, len(seen), shadow=True)
        renderer.end_shadows()
    _draw(renderer, prog, gm, textures, pool, len(seen), shadow=False)
    return len(seen)


def _draw(renderer, prog, gm, textures, pool, count: int, shadow: bool) -> None:
    prog.use()
    prog["u_view_proj"] = to_gl(renderer.view_proj @ SHADOW_PROJECTION if shadow else renderer.view_proj)
    prog["u_shadow"] = 1.0 if shadow else 0.0
    prog["u_eye"] = tuple(float(x) for x in renderer.eye)
    prog["u_light_dir"] = tuple(float(x) for x in LIGHT_DIR)
    prog["u_highlight"] = 0.0
    for mesh, prim, tex in gm.entries:
        if prim.skin is None:
            continue
        c = prim.color
        prog["u_color"] = (float(c[0]), float(c[1]), float(c[2]), SHADOW_ALPHA if shadow else 1.0)
        prog["u_joints"] = len(pool.asset.skins[prim.skin].joints)
        gl.glActiveTexture(gl.GL_TEXTURE1)
        gl.glBindTexture(gl.GL_TEXTURE_2D, textures.items[prim.skin].tex)
        prog["u_palette"] = 1
        use_tex = tex is not None and not shadow
        prog["u_use_texture"] = 1.0 if use_tex else 0.0
        if use_tex:
            gl.glActiveTexture(gl.GL_TEXTURE0)
            gl.glBindTexture(gl.GL_TEXTURE_2D, tex)
            prog["u_texture"] = 0
        mesh.draw(instances=count)
        gl.glActiveTexture(gl.GL_TEXTURE0)
