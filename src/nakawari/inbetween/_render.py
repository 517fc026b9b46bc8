"""Raster rendering of a :class:`StrokeFrame`: anti-aliased lines with per-vertex widths.

Strokes with the same colour and opacity are drawn together into one coverage mask: each
segment is a capsule whose width is interpolated between its two vertices, anti-aliased
from the exact distance of each pixel centre to the segment (vectorised over all segments;
OpenCV's thick lines only come in odd pixel widths). Overlaps take the maximum coverage, so
junctions do not darken. Each mask is then laid over the frame with its colour and
opacity. Deterministic: the same frame gives the same bytes.
"""

from __future__ import annotations

import numpy as np

from ._interp import StrokeFrame

__all__ = ["render_frame"]

def _coverage(mask: np.ndarray, segments: list[tuple[np.ndarray, np.ndarray]]) -> None:
    """Anti-aliased capsules: ``mask = max(mask, coverage)`` for every segment of every stroke.

    A pixel's coverage by a segment is ``clip(r + 0.5 - d, 0, 1)``, ``d`` the distance from
    the pixel centre to the segment and ``r`` half the width interpolated along it (lines
    thinner than 1 px are drawn 1 px wide at that fraction of the ink).
    """
    if not segments:
        return
    pts = np.vstack([p[:-1] for p, _ in segments if len(p) > 1] + [p for p, _ in segments if len(p) == 1])
    nxt = np.vstack([p[1:] for p, _ in segments if len(p) > 1] + [p for p, _ in segments if len(p) == 1])
    w0 = np.concatenate([w[:-1] for p, w in segments if len(p) > 1] + [w for p, w in segments if len(p) == 1])
    w1 = np.concatenate([w[1:] for p, w in segments if len(p) > 1] + [w for p, w in segments if len(p) == 1])
    h, wd = mask.shape
    half = np.maximum(np.maximum(w0, w1), 1.0) / 2.0
    seg_len = np.hypot(*(nxt - pts).T)
    # windows of a few fixed sizes, so the work stays vectorised
    reach = np.ceil(seg_len / 2.0 + half + 1.0).astype(int)
    for rad in np.unique(reach).tolist():
        sel = np.flatnonzero(reach == rad)
        a, b = pts[sel], nxt[sel]
        mid = np.rint((a + b) / 2.0).astype(np.int64)
        off = np.arange(-rad, rad + 1)
        orr, occ = np.meshgrid(off, off, indexing="ij")
        rr = mid[:, :1] + orr.ravel()[None, :]
        cc = mid[:, 1:] + occ.ravel()[None, :]
        ab = b - a
        den = np.maximum((ab * ab).sum(1), 1e-12)[:, None]
        u = np.clip(((rr - a[:, :1]) * ab[:, :1] + (cc - a[:, 1:]) * ab[:, 1:]) / den, 0.0, 1.0)
        dr = rr - (a[:, :1] + u * ab[:, :1])
        dc = cc - (a[:, 1:] + u * ab[:, 1:])
        dist = np.sqrt(dr * dr + dc * dc)
        width = w0[sel][:, None] + u * (w1[sel] - w0[sel])[:, None]
        cov = np.clip(np.maximum(width, 1.0) / 2.0 + 0.5 - dist, 0.0, 1.0) * np.minimum(width, 1.0)
        ok = (cov > 0) & (rr >= 0) & (rr < h) & (cc >= 0) & (cc < wd)
        np.maximum.at(mask.ravel(), (rr[ok] * wd + cc[ok]), cov[ok].astype(mask.dtype))


def render_frame(frame: StrokeFrame, *, background: tuple[int, int, int] = (255, 255, 255)) -> np.ndarray:
    """Draw a frame's strokes on a plain background.

    Parameters
    ----------
    frame : StrokeFrame
        From :func:`nakawari.inbetween.interpolate`.
    background : (int, int, int)
        RGB of the paper.

    Returns
    -------
    (H, W, 3) uint8 RGB

    Examples
    --------
    >>> from nakawari.inbetween import StrokeFrame
    >>> f = StrokeFrame(0.5, (9, 12), ("s1",), (np.array([[4.0, 1.0], [4.0, 10.0]]),),
    ...                 (np.array([3.0, 3.0]),), np.zeros((1, 3), np.uint8), np.ones(1))
    >>> im = render_frame(f)
    >>> int(im[4, 5, 0]), int(im[0, 5, 0])
    (0, 255)
    """
    h, w = frame.shape
    out = np.empty((h, w, 3), np.uint8)
    out[:] = np.asarray(background, np.uint8)
    groups: dict[tuple[int, int, int, float], list[int]] = {}
    for k in range(len(frame.ids)):
        if len(frame.points[k]):
            key = (*(int(v) for v in frame.colours[k]), round(float(frame.opacity[k]), 4))
            groups.setdefault(key, []).append(k)
    for key in sorted(groups):
        ks = groups[key]
        pts = np.vstack([frame.points[k] for k in ks])
        pad = float(max(np.max(frame.widths[k]) for k in ks)) / 2.0 + 2.0
        r0, c0 = (max(0, int(v)) for v in np.floor(pts.min(0) - pad))
        r1 = min(h, int(np.ceil(pts[:, 0].max() + pad)) + 1)
        c1 = min(w, int(np.ceil(pts[:, 1].max() + pad)) + 1)
        if r0 >= r1 or c0 >= c1:
            continue
        mask = np.zeros((r1 - r0, c1 - c0), np.float32)
        origin = np.array([r0, c0], np.float64)
        _coverage(mask, [(frame.points[k] - origin, np.asarray(frame.widths[k], np.float64)) for k in ks])
        rr, cc = np.nonzero(mask)
        a = (mask[rr, cc] * np.float32(key[3]))[:, None]
        rr += r0
        cc += c0
        sub = out[rr, cc].astype(np.float32)
        sub += a * (np.array(key[:3], np.float32) - sub)
        out[rr, cc] = np.clip(np.rint(sub), 0, 255).astype(np.uint8)
    return out
