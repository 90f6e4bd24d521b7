"""Debug lines and points collected during a frame (by the `debug_draw` hook), drawn
once at its end. Plain lists: no OpenGL here."""

from __future__ import annotations


class DebugLines:
    """`line(a, b, color)` and `point(p, color)`; colours are RGB in [0, 1].

    >>> d = DebugLines(); d.line((0, 0, 0), (1, 0, 0)); len(d.segments)
    2
    """

    def __init__(self) -> None:
        self.segments: list = []
        self.segment_colors: list = []
        self.points: list = []
        self.point_colors: list = []
        self.on_top_segments: list = []
        self.on_top_colors: list = []

    def line(self, a, b, color=(1.0, 1.0, 0.0), on_top: bool = False) -> None:
        """A segment from a to b; `on_top` draws it over the geometry (bones, say)."""
        if on_top:
            self.on_top_segments += [tuple(a), tuple(b)]
            self.on_top_colors += [tuple(color)] * 2
        else:
            self.segments += [tuple(a), tuple(b)]
            self.segment_colors += [tuple(color)] * 2

    def polyline(self, points, color=(1.0, 1.0, 0.0), on_top: bool = False) -> None:
        pts = [tuple(p) for p in points]
        for a, b in zip(pts, pts[1:], strict=False):
            self.line(a, b, color, on_top)

    def point(self, p, color=(1.0, 1.0, 1.0)) -> None:
        self.points.append(tuple(p))
        self.point_colors.append(tuple(color))

    def clear(self) -> None:
        for lst in (self.segments, self.segment_colors, self.points, self.point_colors,
                    self.on_top_segments, self.on_top_colors):
            lst.clear()
