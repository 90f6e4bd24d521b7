"""Picking and dragging with the mouse (hw3's target, hw4's bodies), as a plugin.

A scene turns it on with a `picking:` section; its key (SPACE, as in the seed) toggles
pick mode, which freezes the camera. In pick mode a left press casts the screen-to-world
ray and grabs the nearest `pickable` entity it hits (highlighted while held); dragging
moves the grabbed point on the plane through it facing the camera, or, with SHIFT held,
on the horizontal plane through it (along the floor). Entities whose pickable `mode` is
`spring` are not moved: their `drag_point` is published for a mouse spring (physics).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from engine.animation.character import Character
from engine.components import Material, Shape, Transform
from engine.core import camera as cam_math
from engine.keys import check_key
from engine.plugins import hookimpl


@dataclass
class Picking:
    """The scene's `picking:` section: the key that toggles pick mode."""

    key: str = "SPACE"
    freeze_camera: bool = True

    def __post_init__(self) -> None:
        check_key(self.key)  # a misspelt key would never match a key event


@dataclass
class Pickable:
    """An entity the mouse can grab: `radius` of its pick sphere (0: from its shape);
    `move` sets its position, `spring` only publishes the drag point."""

    radius: float = 0.0
    mode: Literal["move", "spring"] = "move"

    def __post_init__(self) -> None:
        if self.radius < 0:
            raise ValueError("radius must be 0 or more")


@dataclass
class PickState:
    """What the mouse holds: the resource `app.resources[PickState]` (`.picking`)."""

    resource_name = "picking"

    active: bool = False
    entity: int | None = None
    plane_point: np.ndarray | None = None
    plane_normal: np.ndarray | None = None
    grab_offset: np.ndarray = field(default_factory=lambda: np.zeros(3))  # entity - grab point
    drag_point: np.ndarray | None = None   # where the grabbed point should be now
    local_grab: np.ndarray | None = None   # the grabbed point in the entity's frame
    shift: bool = False


@hookimpl
def register_components(registry):
    registry.component("pickable", Pickable)
    registry.section("picking", Picking)


@hookimpl
def scene_loaded(app):
    if "picking" in app.sections:
        app.resources.insert(PickState())


def pick_radius(app, entity: int, p: Pickable) -> float:
    if p.radius > 0:
        return p.radius
    shape = app.world.try_get(entity, Shape)
    if shape is None:
        return 0.25
    if shape.kind == "sphere":
        return shape.radius
    if shape.kind == "capsule":
        return shape.radius + shape.height / 2
    return float(np.linalg.norm(shape.size)) / 2


def pick_sphere(app, entity: int, tr: Transform, p: Pickable) -> tuple[np.ndarray, float]:
    """The sphere a ray must hit: for a character without a set radius, the bounds of
    its current skinned pose (a raised arm is inside), else around its position."""
    ch = app.world.try_get(entity, Character)
    if p.radius == 0 and ch is not None and ch.pool is not None:
        from engine.animation.bounds import member_sphere

        return member_sphere(ch.pool, ch.index, tr.matrix())
    return tr.position, pick_radius(app, entity, p)


def ray_at(app, event):
    return cam_math.screen_to_ray(app.camera, event.x, event.y, app.input.width, app.input.height)


def _plane(app, st: PickState, point: np.ndarray, shift: bool) -> None:
    st.plane_point = point.copy()
    if shift:
        st.plane_normal = np.array([0.0, 1.0, 0.0])
    else:
        st.plane_normal = cam_math.eye(app.camera) - app.camera.target
        st.plane_normal /= np.linalg.norm(st.plane_normal)
    st.shift = shift


def _set_highlight(app, entity: int | None, on: bool) -> None:
    if entity is None:
        return
    mat = app.world.try_get(entity, Material)
    if mat is not None:
        mat.highlight = on


@hookimpl(tryfirst=True)
def input_event(app, event):
    st: PickState | None = app.resources.get(PickState)
    if st is None:
        return None
    cfg: Picking = app.sections["picking"]
    if event.type == "key_press" and event.key == cfg.key:
        st.active = not st.active
        if cfg.freeze_camera and app.camera is not None:
            app.camera.frozen = st.active
        if not st.active:
            _release(app, st)
        return True
    if not st.active:
        return None
    if event.type == "mouse_press" and event.button == "left":
        origin, direction = ray_at(app, event)
        best = None
        for entity, tr, p in app.world.query(Transform, Pickable):
            centre, radius = pick_sphere(app, entity, tr, p)
            s = cam_math.ray_sphere(origin, direction, centre, radius)
            if s is not None and (best is None or s < best[0]):
                best = (s, entity, tr)
        if best is not None:
            s, entity, tr = best
            hit = origin + s * direction
            st.entity = entity
            _plane(app, st, hit, "SHIFT" in (event.modifiers or []))
            st.grab_offset = tr.position - hit
            st.drag_point = hit
            from engine.math.quat import conj, rotate

            st.local_grab = rotate(conj(tr.rotation), hit - tr.position)
            _set_highlight(app, entity, True)
        return True
    if event.type == "mouse_drag" and st.entity is not None:
        origin, direction = ray_at(app, event)
        shift = "SHIFT" in (event.modifiers or [])
        if shift != st.shift:  # the modifier changed: a new plane through where it is now
            _plane(app, st, st.drag_point, shift)
        hit = cam_math.ray_plane(origin, direction, st.plane_point, st.plane_normal)
        if hit is not None:
            st.drag_point = hit
            p = app.world.get(st.entity, Pickable)
            if p.mode == "move":
                app.world.get(st.entity, Transform).position = hit + st.grab_offset
        return True
    if event.type == "mouse_release" and event.button == "left":
        _release(app, st)
        return True
    return True if event.type.startswith("mouse") else None


def _release(app, st: PickState) -> None:
    _set_highlight(app, st.entity, False)
    st.entity = None
    st.drag_point = None
    st.local_grab = None


@hookimpl
def dump_metrics(app):
    st: PickState | None = app.resources.get(PickState)
    if st is None:
        return None
    return {"pick_mode": st.active, "picked": app.world.name_of(st.entity) if st.entity is not None else None}
