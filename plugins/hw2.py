"""hw2: the character walks a C1 cubic Bezier path through the points of a file, with an
arc-length table, ease-in / cruise / ease-out speed control, the walk cycle synced to the
speed (no foot sliding), and center-of-interest orientation. The curve and its control
polygon are drawn; SPACE still cycles the render modes (through hw1, which hw2 scenes
name too)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from engine.animation import curve_follow as cf
from engine.animation.character import Character, resolve_asset
from engine.animation.locomotion import stride_speed, sync_walk
from engine.assets.path_points import load_points
from engine.components import Transform
from engine.math.quat import about_y
from engine.plugins import hookimpl

CURVE_COLOR = (0.95, 0.55, 0.1)
POLYGON_COLOR = (0.35, 0.35, 0.45)
POINT_COLOR = (0.1, 0.1, 0.9)
COI_COLOR = (0.9, 0.1, 0.6)


@dataclass
class PathWalk:
    """Walk a path: the points file, the spline's tangent factor, open or closed, the
    cruise speed (m/s), ease-in and ease-out times (s), the ease kind, and how far ahead
    (m of arc length) the center of interest sits."""

    points: str = "assets/character_path_points.txt"
    tangent_factor: float = 0.15
    closed: bool = False
    speed: float = 1.2
    ease_in: float = 1.5
    ease_out: float = 2.0
    ease: Literal["parabolic", "sine"] = "parabolic"
    lookahead: float = 0.8
    walk_clip: str = "walk"
    idle_clip: str = "idle"
    run_clip: str = "run"       # blended in above the walk's stride speed ('' or a model without it: walk only)
    path: Any = field(default=None, init=False, repr=False)
    time: float = field(default=0.0, init=False)
    distance: float = field(default=0.0, init=False)
    velocity: float = field(default=0.0, init=False)
    heading: float = field(default=0.0, init=False)
    unit_speed: float = field(default=1.0, init=False)
    run: Any = field(default=None, init=False, repr=False)   # the RunBlend (engine/animation/run_blend.py)

    def __post_init__(self) -> None:
        if not 0 < self.tangent_factor <= 1:
            raise ValueError("tangent_factor must lie in (0, 1]")
        if not self.speed > 0:
            raise ValueError("speed: the cruise speed must be above 0 m/s")
        if self.ease_in < 0 or self.ease_out < 0:
            raise ValueError("ease_in and ease_out must be 0 or more seconds")
        if self.lookahead <= 0:
            raise ValueError("lookahead must be above 0 metres")


@hookimpl
def register_components(registry):
    registry.component("path_walk", PathWalk)


@hookimpl
def scene_loaded(app):
    for entity, pw in app.world.query(PathWalk):
        where = app.field(entity, "path_walk")
        ch = app.world.try_get(entity, Character)
        if ch is None:
            raise app.scene.lines.error(where, "path_walk needs a character on the same entity")
        pts = load_points(resolve_asset(pw.points, app.scene.path))
        try:
            pw.path = cf.make_path(pts, pw.tangent_factor, pw.closed, pw.speed, pw.ease_in, pw.ease_out,
                                   pw.ease, pw.lookahead)
        except ValueError as exc:
            raise app.scene.lines.error(where, f"path_walk: {exc}") from None
        try:
            pw.unit_speed = stride_speed(ch, pw.walk_clip)
            walk = ch.clip_index(pw.walk_clip)
        except KeyError as exc:
            raise app.scene.lines.error(where + ("walk_clip",), f"path_walk: {exc.args[0]}") from None
        ch.playback.clip, ch.playback.time = walk, 0.0  # double support: both feet down at rest
        pw.run = _run_blend(app, entity, ch, pw.run_clip, walk, pw.idle_clip)
        _place(app, entity, pw, ch)


def _run_blend(app, entity, ch: Character, run_clip: str, walk: int, idle_clip: str):
    """The character's pool blending walk into run by speed (None: no run clip)."""
    from engine.animation import run_blend

    try:
        return run_blend.attach(ch.pool, walk, run_clip, ch.clip_index(idle_clip) if idle_clip else None)
    except (KeyError, ValueError) as exc:
        msg = exc.args[0] if isinstance(exc, KeyError) else str(exc)
        raise app.scene.lines.error(app.field(entity, "path_walk", "run_clip"), f"path_walk: {msg}") from None


def _place(app, entity, pw: PathWalk, ch: Character) -> None:
    path = pw.path
    pw.distance = float(path.ease.distance(pw.time))
    pw.velocity = float(path.ease.velocity(pw.time))
    pos = cf.at_distance(path, pw.distance)
    pw.heading = cf.heading_towards(pos, cf.center_of_interest(path, pw.distance), pw.heading)
    tr = app.world.get(entity, Transform)
    tr.position = np.array([pos[0], 0.0, pos[2]])
    tr.rotation = about_y(pw.heading)
    idle = ch.clip_index(pw.idle_clip) if pw.idle_clip else None
    unit = pw.unit_speed if pw.run is None else pw.run.unit_speed(ch.index, pw.velocity)
    sync_walk(ch, pw.velocity, ch.clip_index(pw.walk_clip), idle, unit)


@hookimpl
def fixed_update(app, dt):
    for entity, pw, ch in app.world.query(PathWalk, Character):
        pw.time += dt
        _place(app, entity, pw, ch)


@hookimpl
def debug_draw(app, lines):
    for _, pw in app.world.query(PathWalk):
        path = pw.path
        u = np.linspace(0, path.spline.segments, path.spline.segments * 24 + 1)
        lines.polyline(path.spline.point(u) + [0, 0.01, 0], CURVE_COLOR)
        ctrl = path.spline.control.reshape(-1, 3)
        lines.polyline(ctrl + [0, 0.005, 0], POLYGON_COLOR)
        for p in path.points:
            lines.point(p + [0, 0.01, 0], POINT_COLOR)
        lines.point(cf.center_of_interest(path, pw.distance) + [0, 0.02, 0], COI_COLOR)


@hookimpl
def dump_metrics(app):
    for entity, pw in app.world.query(PathWalk):
        out = {"arc_length": pw.distance, "speed": pw.velocity, "heading": pw.heading}
        ch = app.world.try_get(entity, Character)
        if pw.run is not None and ch is not None:
            out["run_share"] = float(pw.run.u[ch.index])   # the run blend is the pool's: this walker's row
        return out
    return None


@hookimpl
def suggested_seconds(app):
    times = [pw.path.ease.duration + 1.5 for _, pw in app.world.query(PathWalk)]
    return max(times) if times else None


@hookimpl
def plot(app, history, figure):
    walkers = list(app.world.query(PathWalk))
    if not walkers:
        return None
    _, pw = walkers[0]
    path = pw.path
    t = np.array([h["t"] for h in history])
    s = np.array([h["metrics"]["arc_length"] for h in history])
    v = np.array([h["metrics"]["speed"] for h in history])
    ax = figure.add_subplot(1, 3, 1)
    curve = path.spline.point(np.linspace(0, path.spline.segments, 400))
    ax.plot(curve[:, 0], curve[:, 2], color="tab:orange", label="path")
    ctrl = path.spline.control.reshape(-1, 3)
    ax.plot(ctrl[:, 0], ctrl[:, 2], color="0.6", lw=0.8, ls="--", label="control polygon")
    samples = cf.at_distance(path, path.table.lengths * path.length)
    ax.scatter(samples[::max(1, len(samples) // 150), 0], samples[::max(1, len(samples) // 150), 2], s=4,
               color="tab:blue", label="arc-length samples")
    ax.scatter(path.points[:, 0], path.points[:, 2], color="k", s=14, zorder=3, label="points")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("z (m)")
    ax.set_title("path from above")
    ax.legend(fontsize=7, loc="best")
    ax2 = figure.add_subplot(1, 3, 2)
    ax2.plot(t, s)
    ax2.set_xlabel("t (s)")
    ax2.set_ylabel("arc length (m)")
    ax2.set_title(f"distance over time ({path.length:.2f} m)")
    ax3 = figure.add_subplot(1, 3, 3)
    ax3.plot(t, v)
    ax3.set_xlabel("t (s)")
    ax3.set_ylabel("speed (m/s)")
    ax3.set_title(f"speed ({pw.ease}, cruise {pw.speed:g} m/s)")
    return True

