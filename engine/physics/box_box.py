"""Box against box for many pairs at once, compiled (numba): the separating-axis test over
the 15 axes (three faces each, nine edge pairs), then for a face axis the incident face
clipped against the reference face's sides (up to eight points), for an edge axis the
closest points of the two edges (one). The same method as the Python version this
replaced, one pair per loop turn, so the per-pair cost is microseconds, not numpy calls.

A contact is (a, b, point, normal, depth), the normal from b towards a (a is pushed
along it), depth > 0 overlap."""

from __future__ import annotations

import numpy as np
from numba import njit

from engine.physics.segments import closest
from engine.physics.shapes import MARGIN

FACE_BIAS = 1e-4  # an edge axis wins over a face axis only by this much overlap (stable manifolds)
_CORNERS = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])


@njit(cache=True)
def _dot(a, b) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@njit(cache=True)
def _to_local_into(dst, r, axes, v) -> None:
    """dst[r] = components of v along a box's three axes (rows of `axes`)."""
    for k in range(3):
        dst[r, k] = _dot(axes[k], v)


@njit(cache=True)
def _copy(dst, r, src) -> None:
    """dst[r] = src, element by element (array expressions and slice assignments are what
    makes numba's compile take seconds; these loops compile in a fraction of that)."""
    for k in range(3):
        dst[r, k] = src[k]


@njit(cache=True)
def _clip(src, count, dst, axis, sign, limit):
    """Sutherland-Hodgman: the part of polygon src[:count] with sign * p[axis] <= limit, into dst."""
    res = 0
    for idx in range(count):
        p, q = src[idx], src[(idx + 1) % count]
        dp, dq = sign * p[axis] - limit, sign * q[axis] - limit
        if dp <= 0.0:
            _copy(dst, res, p)
            res += 1
        if (dp <= 0.0) != (dq <= 0.0):
            f = dp / (dp - dq)
            for k in range(3):
                dst[res, k] = p[k] + (q[k] - p[k]) * f
            res += 1
    return res


@njit(cache=True)
def _clip_faces(cr, rr, hr, k, n, ci, ri, hi, inc, ref, out_a, out_b, out_p, out_n, out_d, count, buf, tmp):
    """The incident box's face most against the reference face (axis k, outward normal n),
    clipped to the reference face's rectangle in the reference box's frame; points under
    the face are contacts. rr, ri: each box's axes as rows. Returns the new count."""
    m = 0
    best = -1.0
    for t in range(3):
        c = abs(_dot(ri[t], n))
        if c > best:
            best, m = c, t
    s = -1.0 if _dot(ri[m], n) > 0.0 else 1.0
    u, v = (1, 2) if m == 0 else ((0, 2) if m == 1 else (0, 1))
    rel = tmp[15]   # scratch: clipping never fills past eight points
    for c in range(4):
        for e in range(3):   # (k is the reference face's axis)
            rel[e] = (ci[e] + ri[m, e] * (hi[m] * s) + (_CORNERS[c, 0] * hi[u]) * ri[u, e]
                      + (_CORNERS[c, 1] * hi[v]) * ri[v, e]) - cr[e]
        _to_local_into(buf, c, rr, rel)
    num = np.int64(4)
    for t in range(3):
        if t == k:
            continue
        num = _clip(buf, num, tmp, t, 1.0, hr[t])
        if num == 0:
            return count
        num = _clip(tmp, num, buf, t, -1.0, hr[t])
        if num == 0:
            return count
    side = 1.0 if _dot(rr[k], n) > 0.0 else -1.0
    for idx in range(num):
        depth = hr[k] - side * buf[idx, k]
        if depth > -MARGIN:
            out_a[count], out_b[count] = inc, ref
            p = buf[idx]
            for e in range(3):
                world = rr[0, e] * p[0] + rr[1, e] * p[1] + rr[2, e] * p[2]
                out_p[count, e] = cr[e] + world + n[e] * (0.5 * depth)
            _copy(out_n, count, n)
            out_d[count] = depth
            count += 1
    return count


@njit(cache=True)
def _sat(ra, rb, ha, hb, d, axes, ids, overlap, dist, apart):
    """The separating-axis test of boxes A and B (axes as rows ra, rb; half extents ha, hb;
    d from A's centre to B's): fills each axis (unit), its code (0-2 A's faces, 3-5 B's,
    6 + 3 ka + kb the cross of A's edge ka and B's kb, left out where they are parallel),
    the centres' distance along it and the overlap (> 0: overlapping along it). Returns
    the axes' count, or -1 as soon as one separates them by more than `apart`."""
    na = 0
    for k in range(3):
        _copy(axes, na, ra[k])
        ids[na] = k
        na += 1
    for k in range(3):
        _copy(axes, na, rb[k])
        ids[na] = 3 + k
        na += 1
    for ka in range(3):
        for kb in range(3):
            p, q = ra[ka], rb[kb]
            e0, e1, e2 = p[1] * q[2] - p[2] * q[1], p[2] * q[0] - p[0] * q[2], p[0] * q[1] - p[1] * q[0]
            length = np.sqrt(e0 * e0 + e1 * e1 + e2 * e2)
            if length > 1e-6:
                axes[na, 0], axes[na, 1], axes[na, 2] = e0 / length, e1 / length, e2 / length
                ids[na] = 6 + 3 * ka + kb
                na += 1
    for s in range(na):
        ax = axes[s]
        pa = abs(_dot(ax, ra[0])) * ha[0] + abs(_dot(ax, ra[1])) * ha[1] + abs(_dot(ax, ra[2])) * ha[2]
        pb = abs(_dot(ax, rb[0])) * hb[0] + abs(_dot(ax, rb[1])) * hb[1] + abs(_dot(ax, rb[2])) * hb[2]
        dist[s] = _dot(ax, d)
        overlap[s] = pa + pb - abs(dist[s])
        if overlap[s] < -apart:
            return -1
    return na


@njit(cache=True)
def gaps(xa, ra, ha, xb, rb, hb):
    """(M, 15) the gaps (minus the overlaps of `_sat`) of box A (centre xa, axes as rows ra,
    half extents ha) from each box B (xb (M, 3), rb (M, 3, 3) rows, hb (M, 3)), by axis
    code; -inf for a cross of parallel edges. A row's max is the separating-axis gap:
    never more than the true distance, positive exactly when they are apart
    (engine.physics.separation)."""
    m = len(xb)
    out = np.full((m, 15), -np.inf)
    axes, ids, overlap, dist = np.empty((15, 3)), np.empty(15, dtype=np.int64), np.empty(15), np.empty(15)
    d = np.empty(3)
    for r in range(m):
        for k in range(3):
            d[k] = xb[r, k] - xa[k]
        na = _sat(ra, rb[r], ha, hb[r], d, axes, ids, overlap, dist, np.inf)
        for s in range(na):
            out[r, ids[s]] = -overlap[s]
    return out


@njit(cache=True)
def _pair(i, j, x, axes_of, half, out_a, out_b, out_p, out_n, out_d, count, work):
    axes, ids, overlap, dist, buf, tmp, d, axis = work
    ra, rb = axes_of[i], axes_of[j]
    ha, hb = half[i], half[j]
    for k in range(3):
        d[k] = x[j, k] - x[i, k]
    na = _sat(ra, rb, ha, hb, d, axes, ids, overlap, dist, MARGIN)
    if na < 0:
        return count
    face = 0
    for s in range(1, 6):
        if overlap[s] < overlap[face]:
            face = s
    best = face
    if na > 6:
        edge = 6
        for s in range(7, na):
            if overlap[s] < overlap[edge]:
                edge = s
        if overlap[edge] < overlap[face] - FACE_BIAS:
            best = edge
    sign = 1.0 if dist[best] >= 0.0 else -1.0
    for k in range(3):
        axis[k] = axes[best, k] * sign   # from box i towards box j
    code = ids[best]
    if code >= 6:
        ka, kb = (code - 6) // 3, (code - 6) % 3
        pa = x[i].copy()
        pb = x[j].copy()
        for t in range(3):
            sa, sb = ha[t] * np.sign(_dot(ra[t], axis)), hb[t] * -np.sign(_dot(rb[t], axis))
            for k in range(3):
                if t != ka:
                    pa[k] += ra[t, k] * sa
                if t != kb:
                    pb[k] += rb[t, k] * sb
        ends = np.empty((4, 3))
        for k in range(3):
            ends[0, k], ends[1, k] = pa[k] - ra[ka, k] * ha[ka], pa[k] + ra[ka, k] * ha[ka]
            ends[2, k], ends[3, k] = pb[k] - rb[kb, k] * hb[kb], pb[k] + rb[kb, k] * hb[kb]
        p, q = closest(ends[0], ends[1], ends[2], ends[3])
        out_a[count], out_b[count] = j, i
        for k in range(3):
            out_p[count, k] = 0.5 * (p[k] + q[k])
        _copy(out_n, count, axis)
        out_d[count] = overlap[best]
        return count + 1
    if code < 3:   # i holds the reference face, j is incident; push j along +axis
        return _clip_faces(x[i], ra, ha, code, axis, x[j], rb, hb, j, i, out_a, out_b, out_p, out_n, out_d, count,
                           buf, tmp)
    return _clip_faces(x[j], rb, hb, code - 3, -axis, x[i], ra, ha, i, j, out_a, out_b, out_p, out_n, out_d, count,
                       buf, tmp)


@njit(cache=True)
def find(pairs, x, axes_of, half):
    """Contacts of box pairs (P, 2): arrays a, b, point, normal, depth (pairs in order).
    axes_of (N, 3, 3): each body's axes as rows (its rotation matrix transposed)."""
    cap = 8 * len(pairs)
    out_a = np.empty(cap, dtype=np.int64)
    out_b = np.empty(cap, dtype=np.int64)
    out_p = np.empty((cap, 3))
    out_n = np.empty((cap, 3))
    out_d = np.empty(cap)
    count = np.int64(0)   # not a literal 0: one specialisation of _pair, not two
    work = (np.empty((15, 3)), np.empty(15, dtype=np.int64), np.empty(15), np.empty(15), np.empty((16, 3)),
            np.empty((16, 3)), np.empty(3), np.empty(3))
    for s in range(len(pairs)):
        count = _pair(pairs[s, 0], pairs[s, 1], x, axes_of, half, out_a, out_b, out_p, out_n, out_d, count, work)
    return out_a[:count], out_b[:count], out_p[:count], out_n[:count], out_d[:count]
