"""Raster rendering of a :class:`StrokeFrame`: anti-aliased lines with per-vertex widths.

Strokes with the same colour and opacity are drawn together into one coverage mask with
OpenCV's anti-aliased polylines (sub-pixel vertices, 1/16 px); a stroke whose width
changes is cut into runs of equal rounded width. Each mask is then laid over the frame
with its colour and opacity. Deterministic: the same frame gives the same bytes.
"""

from __future__ import annotations

import cv2
import numpy as np

from ._interp import StrokeFrame

__all__ = ["render_frame"]

_SHIFT = 4  # cv2 fixed-point bits for sub-pixel vertices


def _draw(mask: np.ndarray, points: np.ndarray, widths: np.ndarray) -> None:
    xy = np.rint(points[:, ::-1] * (1 << _SHIFT)).astype(np.int32)  # (x, y) for cv2
    if len(xy) == 1:
        xy = np.vstack([xy, xy])
        widths = np.repeat(widths[:1], 2)
    seg = np.maximum(1, np.rint(0.5 * (widths[:-1] + widths[1:]))).astype(int)
    cuts = np.flatnonzero(np.diff(seg)) + 1
    starts = np.concatenate([[0], cuts])
    ends = np.concatenate([cuts, [len(seg)]])
    for s, e in zip(starts.tolist(), ends.tolist()):
        run = xy[s : e + 1].reshape(-1, 1, 2)
        cv2.polylines(mask, [run], False, 255, thickness=int(seg[s]), lineType=cv2.LINE_AA, shift=_SHIFT)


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
    out = np.empty((h, w, 3), np.float32)
    out[:] = np.asarray(background, np.float32)
    groups: dict[tuple[int, int, int, float], list[int]] = {}
    for k in range(len(frame.ids)):
        key = (*(int(v) for v in frame.colours[k]), round(float(frame.opacity[k]), 4))
        groups.setdefault(key, []).append(k)
    mask = np.zeros((h, w), np.uint8)
    for key in sorted(groups):
        ks = groups[key]
        mask[:] = 0
        lo = np.array([h, w])
        hi = np.array([0, 0])
        for k in ks:
            p = frame.points[k]
            if len(p) == 0:
                continue
            _draw(mask, p, frame.widths[k])
            pad = float(np.max(frame.widths[k])) + 2
            lo = np.minimum(lo, np.floor(p.min(0) - pad).astype(int))
            hi = np.maximum(hi, np.ceil(p.max(0) + pad).astype(int) + 1)
        r0, c0 = max(0, int(lo[0])), max(0, int(lo[1]))
        r1, c1 = min(h, int(hi[0])), min(w, int(hi[1]))
        if r0 >= r1 or c0 >= c1:
            continue
        a = mask[r0:r1, c0:c1].astype(np.float32) * np.float32(key[3] / 255.0)
        colour = np.array(key[:3], np.float32)
        sub = out[r0:r1, c0:c1]
        sub += a[:, :, None] * (colour - sub)
    return np.clip(np.rint(out), 0, 255).astype(np.uint8)
