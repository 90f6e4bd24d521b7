"""Orbit-camera maths with no OpenGL: eye position, view and projection matrices, and
the screen-to-world ray used for picking (window pixels, origin at the bottom left, as
pyglet reports them)."""

from __future__ import annotations

import math

import numpy as np

from engine.components import Camera
from engine.math.mat import look_at, perspective

MIN_PITCH, MAX_PITCH = -1.45, 1.45


def eye(cam: Camera) -> np.ndarray:
    """The camera position: `distance` from the target at the camera's yaw and pitch."""
    cp = math.cos(cam.pitch)
    offset = np.array([math.sin(cam.yaw) * cp, math.sin(cam.pitch), math.cos(cam.yaw) * cp])
    return cam.target + cam.distance * offset


def orientation(cam: Camera) -> np.ndarray:
    """The camera's rotation [x, y, z, w]: yaw about +Y, then pitch down towards the target."""
    from engine.math.quat import about_y, from_axis_angle, mul

    return mul(about_y(cam.yaw), from_axis_angle([1.0, 0.0, 0.0], -cam.pitch))


def view_matrix(cam: Camera) -> np.ndarray:
    return look_at(eye(cam), cam.target)


def projection_matrix(cam: Camera, width: float, height: float) -> np.ndarray:
    return perspective(math.radians(cam.fov_deg), width / max(height, 1.0), cam.near, cam.far)


def screen_to_ray(cam: Camera, x: float, y: float, width: float, height: float):
    """World-space ray `(origin, unit direction)` through window pixel (x, y).

    >>> c = Camera(target=np.zeros(3), distance=5.0, yaw=0.0, pitch=0.0)
    >>> o, d = screen_to_ray(c, 640, 360, 1280, 720)
    >>> bool(np.allclose(o, [0, 0, 5]) and np.allclose(d, [0, 0, -1]))
    True
    """
    ndc = np.array([2.0 * x / width - 1.0, 2.0 * y / height - 1.0, 1.0, 1.0])
    inv = np.linalg.inv(projection_matrix(cam, width, height) @ view_matrix(cam))
    far = inv @ ndc
    far = far[:3] / far[3]
    origin = eye(cam)
    d = far - origin
    return origin, d / np.linalg.norm(d)


def ray_plane(origin: np.ndarray, direction: np.ndarray, point: np.ndarray, normal: np.ndarray):
    """Where the ray meets the plane through `point` with `normal`, or None (parallel or
    behind the origin)."""
    denom = float(np.dot(direction, normal))
    if abs(denom) < 1e-9:
        return None
    s = float(np.dot(point - origin, normal)) / denom
    return None if s < 0 else origin + s * direction


def ray_sphere(origin: np.ndarray, direction: np.ndarray, center: np.ndarray, radius: float):
    """Distance along the ray to the first hit of the sphere, or None."""
    oc = origin - center
    b = float(np.dot(oc, direction))
    c = float(np.dot(oc, oc)) - radius * radius
    disc = b * b - c
    if disc < 0:
        return None
    s = -b - math.sqrt(disc)
    if s < 0:
        s = -b + math.sqrt(disc)
    return s if s >= 0 else None


def orbit(cam: Camera, dyaw: float, dpitch: float) -> None:
    """Turn the camera around its target; pitch stays short of straight up or down."""
    cam.yaw = (cam.yaw + dyaw) % (2 * math.pi)
    cam.pitch = min(MAX_PITCH, max(MIN_PITCH, cam.pitch + dpitch))


def zoom(cam: Camera, factor: float) -> None:
    """Scale the distance to the target, within sane bounds."""
    cam.distance = min(cam.far * 0.5, max(cam.near * 4, cam.distance * factor))


def move_target(cam: Camera, forward: float, right: float) -> None:
    """Slide the target along the floor, relative to where the camera looks."""
    fwd = np.array([-math.sin(cam.yaw), 0.0, -math.cos(cam.yaw)])
    side = np.array([math.cos(cam.yaw), 0.0, -math.sin(cam.yaw)])
    cam.target = cam.target + forward * fwd + right * side
