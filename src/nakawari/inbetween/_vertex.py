"""Vertex correspondence of a matched stroke pair.

Both strokes are resampled by arc length to the same number of vertices. Before that,
stroke A is mapped into B's frame by the motion of its areas (``a_moved``), and

* **direction**: B is reversed when that lowers the summed distance between the two
  resampled polylines;
* **closed strokes** (loops such as an eye outline, whose ends meet): B's starting point is
  rolled round the loop to the cyclic shift (and direction) with the least distance;
* **partial overlap** (the same line split at different junctions in A and B): the end
  points of each stroke are projected onto the other's arc length. Where B's first vertex
  lies on A (within ``tol`` px) well inside it, A has a lead that B lacks, and vice versa;
  likewise at the far end. The correspondence is then piecewise linear in arc length
  through the break points ``(0, 0), (a0, b0), (a1, b1), (L_A, L_B)``: the overlapping
  stretches correspond exactly, and a stretch only one stroke has is matched to the
  other's end point, so it grows out of (or shrinks into) that end as t goes from 0 to 1,
  which is how a junction sliding along a line looks.
"""

from __future__ import annotations

import numpy as np

__all__ = ["align_pair", "arc_lengths", "project", "resample", "sample_at"]


def arc_lengths(points: np.ndarray) -> np.ndarray:
    """(K,) cumulative arc length of a polyline, starting at 0.

    >>> arc_lengths(np.array([[0.0, 0.0], [3.0, 4.0], [3.0, 5.0]])).tolist()
    [0.0, 5.0, 6.0]
    """
    p = np.asarray(points, dtype=np.float64)
    if len(p) < 2:
        return np.zeros(len(p))
    return np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(p, axis=0).T))])


def sample_at(points: np.ndarray, values: np.ndarray | None, s: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
    """Points (and per-vertex values) of a polyline at arc lengths ``s`` (clipped to it)."""
    p = np.asarray(points, dtype=np.float64)
    cum = arc_lengths(p)
    s = np.clip(np.asarray(s, dtype=np.float64), 0.0, cum[-1] if len(cum) else 0.0)
    if len(p) < 2 or cum[-1] <= 0:
        pts = np.repeat(p[:1], len(s), axis=0)
        vals = None if values is None else np.repeat(np.asarray(values, np.float64)[:1], len(s))
        return pts, vals
    pts = np.stack([np.interp(s, cum, p[:, 0]), np.interp(s, cum, p[:, 1])], axis=1)
    vals = None if values is None else np.interp(s, cum, np.asarray(values, np.float64))
    return pts, vals


def resample(points: np.ndarray, n: int) -> np.ndarray:
    """``n`` points evenly spaced by arc length along a polyline (ends kept).

    >>> resample(np.array([[0.0, 0.0], [0.0, 4.0]]), 3).tolist()
    [[0.0, 0.0], [0.0, 2.0], [0.0, 4.0]]
    """
    cum = arc_lengths(points)
    return sample_at(points, None, np.linspace(0.0, cum[-1] if len(cum) else 0.0, int(n)))[0]


def project(points: np.ndarray, q: np.ndarray) -> tuple[float, float]:
    """Arc length along a polyline of the point closest to ``q``, and its distance.

    >>> project(np.array([[0.0, 0.0], [0.0, 10.0]]), np.array([2.0, 4.0]))
    (4.0, 2.0)
    """
    p = np.asarray(points, dtype=np.float64)
    q = np.asarray(q, dtype=np.float64)
    if len(p) < 2:
        return 0.0, float(np.hypot(*(q - p[0])))
    a, b = p[:-1], p[1:]
    ab = b - a
    den = np.maximum((ab * ab).sum(1), 1e-12)
    u = np.clip(((q - a) * ab).sum(1) / den, 0.0, 1.0)
    foot = a + u[:, None] * ab
    d = np.hypot(*(foot - q).T)
    k = int(np.argmin(d))
    cum = arc_lengths(p)
    return float(cum[k] + u[k] * (cum[k + 1] - cum[k])), float(d[k])


def _mean_distance(p: np.ndarray, q: np.ndarray) -> float:
    return float(np.hypot(*(p - q).T).mean())


def _is_closed(points: np.ndarray, length: float, tol: float) -> bool:
    return len(points) > 4 and length > 6 * tol and float(np.hypot(*(points[0] - points[-1]))) <= tol


def _close(points: np.ndarray, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Append the first vertex so the polyline is a closed loop."""
    if np.allclose(points[0], points[-1]):
        return points, values
    return np.vstack([points, points[:1]]), np.concatenate([values, values[:1]])


def _roll_loop(points: np.ndarray, values: np.ndarray, start: float, reverse: bool) -> tuple[np.ndarray, np.ndarray]:
    """A closed loop re-parameterised to start at arc length ``start`` (optionally reversed)."""
    cum = arc_lengths(points)
    total = cum[-1]
    n = max(len(points), 8)
    s = (start + np.linspace(0.0, total, n)) % total
    s[-1] = start % total  # exactly closed
    pts, vals = sample_at(points, values, s)
    if reverse:
        pts, vals = pts[::-1].copy(), vals[::-1].copy()
    return pts, vals


def _end_breaks(a_moved: np.ndarray, b: np.ndarray, tol: float, min_len: float) -> tuple[float, float]:
    """Lead of (A, B) at the start: how far into each stroke the other one begins (one is 0).

    Lengths are in the arc length of ``a_moved`` and ``b`` respectively.
    """
    s_on_b, d_a = project(b, a_moved[0])  # where A's start lies along B
    s_on_a, d_b = project(a_moved, b[0])  # where B's start lies along A
    lead_b = s_on_b if (d_a <= tol and s_on_b > min_len) else 0.0
    lead_a = s_on_a if (d_b <= tol and s_on_a > min_len) else 0.0
    if lead_a > 0 and lead_b > 0:  # contradictory: keep the better-supported one
        if d_b <= d_a:
            lead_b = 0.0
        else:
            lead_a = 0.0
    return lead_a, lead_b


def _piecewise(breaks_a: list[float], breaks_b: list[float], spacing: float) -> tuple[np.ndarray, np.ndarray]:
    """Arc-length samples of A and B, linear between matching break points."""
    sa, sb = [np.zeros(1)], [np.zeros(1)]
    for k in range(len(breaks_a) - 1):
        da = breaks_a[k + 1] - breaks_a[k]
        db = breaks_b[k + 1] - breaks_b[k]
        steps = int(np.ceil(max(da, db) / spacing))
        if steps <= 0:
            continue
        u = np.arange(1, steps + 1) / steps
        sa.append(breaks_a[k] + u * da)
        sb.append(breaks_b[k] + u * db)
    return np.concatenate(sa), np.concatenate(sb)


def align_pair(
    a_points: np.ndarray,
    a_widths: np.ndarray,
    a_moved: np.ndarray,
    b_points: np.ndarray,
    b_widths: np.ndarray,
    *,
    spacing: float = 2.0,
    tol: float = 4.0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Corresponding vertices of a matched stroke pair.

    Parameters
    ----------
    a_points, a_widths : (K, 2), (K,)
        Stroke A (row, col) and its line widths.
    a_moved : (K, 2)
        Stroke A mapped into frame B by its areas' motion (vertex by vertex).
    b_points, b_widths : (L, 2), (L,)
        Stroke B.
    spacing : float
        Target vertex spacing in px (along the longer of the two).
    tol : float
        Distance in px within which an end point counts as lying on the other stroke.

    Returns
    -------
    points_a, widths_a, points_b, widths_b : (N, 2), (N,), (N, 2), (N,)
        Vertex i of A corresponds to vertex i of B.

    Examples
    --------
    B is A reversed and shifted by (1, 0), and A has a 12 px lead that B lacks: that lead
    shrinks into B's end point.

    >>> a = np.array([[0.0, 0.0], [0.0, 40.0]])
    >>> b = np.array([[1.0, 40.0], [1.0, 12.0]])
    >>> pa, wa, pb, wb = align_pair(a, np.ones(2), a + [1.0, 0.0], b, np.ones(2), spacing=4.0)
    >>> pa[:6, 1].tolist(), pb[:6, 1].tolist(), len(pa) == len(pb) == 11
    ([0.0, 4.0, 8.0, 12.0, 16.0, 20.0], [12.0, 12.0, 12.0, 12.0, 16.0, 20.0], True)
    """
    if spacing <= 0:
        raise ValueError(f"spacing: expected a positive number of px, got {spacing!r}")
    a_points = np.asarray(a_points, np.float64)
    b_points = np.asarray(b_points, np.float64)
    a_moved = np.asarray(a_moved, np.float64)
    a_widths = np.asarray(a_widths, np.float64)
    b_widths = np.asarray(b_widths, np.float64)
    len_a, len_b = arc_lengths(a_points)[-1], arc_lengths(b_points)[-1]
    m = 48
    ra = resample(a_moved, m)
    if _is_closed(a_points, len_a, tol) and _is_closed(b_points, len_b, tol):
        # loops: best cyclic start and direction of B, then plain arc-length correspondence
        lb, lw = _close(b_points, b_widths)
        la, law = _close(a_points, a_widths)
        lam = _close(a_moved, a_widths)[0]
        ra = resample(lam, m)
        total_b = arc_lengths(lb)[-1]
        best = (np.inf, 0.0, False)
        for rev in (False, True):
            for k in range(m):
                start = total_b * k / m
                cand = resample(_roll_loop(lb, lw, start, rev)[0], m)
                d = _mean_distance(ra, cand)
                if d < best[0] - 1e-9:
                    best = (d, start, rev)
        lb, lw = _roll_loop(lb, lw, best[1], best[2])
        n = max(2, int(np.ceil(max(arc_lengths(la)[-1], arc_lengths(lb)[-1]) / spacing)) + 1)
        sa = np.linspace(0.0, arc_lengths(la)[-1], n)
        sb = np.linspace(0.0, arc_lengths(lb)[-1], n)
        pa, wa = sample_at(la, law, sa)
        pb, wb = sample_at(lb, lw, sb)
        return pa, wa, pb, wb
    # direction
    if _mean_distance(ra, resample(b_points[::-1], m)) < _mean_distance(ra, resample(b_points, m)):
        b_points, b_widths = b_points[::-1].copy(), b_widths[::-1].copy()
    # partial overlap: leads at both ends, in moved-A and B arc length
    len_am = arc_lengths(a_moved)[-1]
    min_len = max(2.0 * spacing, tol)
    lead_a0, lead_b0 = _end_breaks(a_moved, b_points, tol, min_len)
    lead_a1, lead_b1 = _end_breaks(a_moved[::-1], b_points[::-1], tol, min_len)
    scale = len_a / len_am if len_am > 0 else 1.0  # moved-A arc length -> A arc length
    breaks_a = [0.0, lead_a0 * scale, len_a - lead_a1 * scale, len_a]
    breaks_b = [0.0, lead_b0, len_b - lead_b1, len_b]
    overlap_ok = (
        breaks_a[2] - breaks_a[1] > 0.25 * len_a
        and breaks_b[2] - breaks_b[1] > 0.25 * len_b
    )
    if not overlap_ok:
        breaks_a, breaks_b = [0.0, len_a], [0.0, len_b]
    sa, sb = _piecewise(breaks_a, breaks_b, spacing)
    if len(sa) < 2:
        sa, sb = np.array([0.0, len_a]), np.array([0.0, len_b])
    pa, wa = sample_at(a_points, a_widths, sa)
    pb, wb = sample_at(b_points, b_widths, sb)
    return pa, wa, pb, wb
