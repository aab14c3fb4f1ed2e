"""Plane geometry of polygons and segments (x, y in one plane, any unit): the signed area of a
ring and whether two segments meet. Pure Python: a fin outline, a range boundary or a map's
ring is a few dozen points."""
from __future__ import annotations

from typing import Sequence

Point = Sequence[float]


def signed_area(points: Sequence[Point]) -> float:
    """The shoelace area of the ring through ``points`` (closed or not: a repeated first point
    adds nothing), positive when they run counterclockwise."""
    pts = list(points)
    return sum(x0 * y1 - x1 * y0 for (x0, y0), (x1, y1) in zip(pts, pts[1:] + pts[:1])) / 2.0


def _orient(a: Point, b: Point, c: Point) -> float:
    """Twice the signed area of the triangle a, b, c: which side of a-b the point c lies on."""
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])


def segments_meet(p1: Point, p2: Point, q1: Point, q2: Point) -> bool:
    """Do the segments p1-p2 and q1-q2 share a point (crossing, touching or overlapping)?"""
    d1, d2, d3, d4 = _orient(q1, q2, p1), _orient(q1, q2, p2), _orient(p1, p2, q1), _orient(p1, p2, q2)
    if d1 * d2 < 0 and d3 * d4 < 0:   # each crosses the other's line: a proper crossing
        return True

    def on(a: Point, b: Point, c: Point, d: float) -> bool:   # c on the segment a-b, given collinear
        return d == 0 and min(a[0], b[0]) <= c[0] <= max(a[0], b[0]) and min(a[1], b[1]) <= c[1] <= max(a[1], b[1])
    return on(q1, q2, p1, d1) or on(q1, q2, p2, d2) or on(p1, p2, q1, d3) or on(p1, p2, q2, d4)
