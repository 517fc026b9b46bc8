"""Raster inbetweens made by warping the keys' own pixels along the stroke tracks.

Re-drawing the strokes (:func:`render_frame`) loses what the tracer does not keep: the
exact line edges, texture, tiny marks. Here every pixel near a stroke at time t takes the
displacement of the nearest track vertex (a Voronoi partition of the vertices at t, from
OpenCV's labelled distance transform) and samples key A at ``x - (v_t - v_A)`` and key B at
``x - (v_t - v_B)``. The two are added by their ink (darkness per channel): a matched stroke
with weights ``1 - t`` and ``t``; an unmatched one from its own key, times its opacity (fade,
hold or hide, as for the strokes), and where the flow found its line in the other key
(:attr:`Track.found`) from both keys like a matched one -- so an unmatched stroke of A and
one of B that the flow brings to the same place do not each give half a line.
Only the pixels within half the local line width plus 2 px of a vertex (the band) are
computed this way.

Ink that no stroke carries (marks too faint or small for the tracer, see
:func:`~nakawari.inbetween._flow.loose_ink`) is moved pixel by pixel along the optical flow
where it is consistent (it stays where it is elsewhere) and cross-faded, key A's with
weight ``1 - t`` and key B's with ``t``, each splatted bilinearly. Everything else is paper.
"""

from __future__ import annotations

import cv2
import numpy as np

from .. import _cv
from ._interp import UNMATCHED, Inbetweening, track_positions, vertex_opacity

__all__ = ["warp_frame"]


def warp_frame(
    plan: Inbetweening,
    t: float,
    image_a: np.ndarray | None = None,
    image_b: np.ndarray | None = None,
    *,
    unmatched: str = "fade",
    background: tuple[int, int, int] = (255, 255, 255),
) -> np.ndarray:
    """The inbetween at time ``t`` made of the keys' pixels moved along the tracks.

    Parameters
    ----------
    plan : Inbetweening
        From :func:`plan_inbetween`.
    t : float
        Time in [0, 1].
    image_a, image_b : (H, W, 3) uint8, optional
        The keys (RGB), of the plan's size; by default the plan's own (:attr:`Inbetweening.keys`).
    unmatched : str
        One of :data:`UNMATCHED`.
    background : (int, int, int)
        RGB of the paper.

    Returns
    -------
    (H, W, 3) uint8 RGB
    """
    h, w = plan.shape
    if image_a is None or image_b is None:
        if plan.keys is None:
            raise ValueError("image_a, image_b: expected the two key images (the plan has none), got None")
        image_a = plan.keys[0] if image_a is None else image_a
        image_b = plan.keys[1] if image_b is None else image_b
    for name, im in (("image_a", image_a), ("image_b", image_b)):
        if im.shape != (h, w, 3) or im.dtype != np.uint8:
            raise ValueError(f"{name}: expected ({h}, {w}, 3) uint8, got {im.shape} {im.dtype}")
    if unmatched not in UNMATCHED:
        raise ValueError(f"unmatched: expected one of {', '.join(UNMATCHED)}, got {unmatched!r}")
    t = float(t)
    out = np.empty((h, w, 3), np.uint8)
    out[:] = np.asarray(background, np.uint8)
    # the tracks' vertices at t, their displacement from each key and each key's ink weight
    pos, disp_a, disp_b, w_a, w_b, rads = [], [], [], [], [], []
    for tr, x in zip(plan.tracks, track_positions(plan, t)):
        op = vertex_opacity(tr, t, unmatched)
        if len(x) == 0 or not op.any():
            continue
        if tr.kind == "matched":
            wa, wb = np.full(len(x), 1.0 - t), np.full(len(x), t)
        else:
            # an unmatched stroke gives its own key's ink with its opacity, less where the flow
            # found its line in the other key, which gives the rest
            f = np.zeros(len(x)) if tr.found is None else tr.found
            if tr.kind == "a_only":
                wa, wb = op - f * t, f * t
            else:
                wa, wb = f * (1.0 - t), op - f * (1.0 - t)
        pos.append(x)
        disp_a.append(x - tr.points_a)
        disp_b.append(x - tr.points_b)
        w_a.append(wa)
        w_b.append(wb)
        rads.append(np.maximum(tr.widths_a, tr.widths_b) / 2.0 + 2.0)
    track_box = None  # the window round the tracks
    if pos:
        allp = np.vstack(pos)
        pad = int(np.ceil(max(float(r.max()) for r in rads))) + 1
        r0, c0 = (max(0, int(v) - pad) for v in np.floor(allp.min(0)))
        r1 = min(h, int(np.ceil(allp[:, 0].max())) + pad + 1)
        c1 = min(w, int(np.ceil(allp[:, 1].max())) + pad + 1)
        if r0 < r1 and c0 < c1:
            track_box = (r0, c0, r1, c1)
    loose = _loose_points(plan, t, h, w)
    boxes = [b for b in [track_box, loose[0] if loose else None] if b is not None]
    if not boxes:
        return out
    win = (min(b[0] for b in boxes), min(b[1] for b in boxes), max(b[2] for b in boxes), max(b[3] for b in boxes))
    ink = np.zeros((win[2] - win[0], win[3] - win[1], 3), np.float32)
    if loose:
        _splat(ink, win, *loose[1:])
    if track_box is not None:
        keys = ((image_a, np.vstack(disp_a), np.concatenate(w_a)), (image_b, np.vstack(disp_b), np.concatenate(w_b)))
        _track_ink(ink, win, allp, np.concatenate(rads), keys, *track_box)
    np.subtract(np.asarray(background, np.float32), ink, out=ink)
    np.clip(ink, 0.0, 255.0, out=ink)
    out[win[0] : win[2], win[1] : win[3]] = cv2.convertScaleAbs(ink)  # rounds to uint8
    return out


def _track_ink(
    ink: np.ndarray, win: tuple[int, int, int, int], points: np.ndarray, rad: np.ndarray, keys: tuple,
    r0: int, c0: int, r1: int, c1: int,
) -> None:
    """Add the keys' ink carried by the tracks, inside the window [r0, r1) x [c0, c1), to
    ``ink`` (which covers ``win``): each pixel of the band round the vertices ``points``
    takes its nearest vertex's displacement from each key, ``keys`` = ((image, (N, 2)
    displacements, (N,) weights), ...)."""
    v, dist = _voronoi(points, r0, c0, r1, c1)
    rr, cc = np.nonzero(dist <= rad[v])  # the band round the strokes, only there
    if len(rr) == 0:
        return
    vv = v[rr, cc]
    rr += r0
    cc += c0
    for image, d, weight in keys:
        wv = weight[vv].astype(np.float32)
        on = wv > 0
        if not on.any():
            continue
        r, c, dv = rr[on], cc[on], d[vv[on]]
        sample = _sample_points(image, r - dv[:, 0], c - dv[:, 1])
        ink[r - win[0], c - win[1]] += (255.0 - sample) * wv[on, None]


def _sample_points(image: np.ndarray, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
    """(N, 3) float32 bilinear samples of an RGB image at (row, col) points."""
    n = len(rows)
    width = 1024  # cv2.remap wants maps under 32767 on each side
    height = -(-n // width)
    maps = np.zeros((2, height * width), np.float32)
    maps[0, :n] = cols
    maps[1, :n] = rows
    out = cv2.remap(image, maps[0].reshape(height, width), maps[1].reshape(height, width), cv2.INTER_LINEAR,
                    borderMode=cv2.BORDER_REPLICATE)  # (x, y) maps  # fmt: skip
    return out.reshape(-1, 3)[:n].astype(np.float32)


def _voronoi(p: np.ndarray, r0: int, c0: int, r1: int, c1: int) -> tuple[np.ndarray, np.ndarray]:
    """Index of the nearest of the points ``p`` (row, col) and its distance, for every pixel
    of the window ``[r0, r1) x [c0, c1)``. Where several points fall on one pixel, the first
    (lowest index) wins."""
    rr = np.clip(np.rint(p[:, 0]).astype(np.int64), r0, r1 - 1) - r0
    cc = np.clip(np.rint(p[:, 1]).astype(np.int64), c0, c1 - 1) - c0
    seeds = np.zeros((r1 - r0, c1 - c0), np.int64)
    order = np.arange(len(p))[::-1]
    seeds[rr[order], cc[order]] = order + 1
    dist, nearest = _cv.nearest_core(seeds > 0, seeds)
    return nearest - 1, dist


def _loose_points(plan: Inbetweening, t: float, h: int, w: int) -> tuple | None:
    """(box, points, ink) of the keys' ink no track carries at time t: each mark moved its
    share of the way along its flow (0 where the flow was not consistent), key A's with
    weight ``1 - t`` and key B's with ``t``; None when there is none."""
    if plan.loose is None:
        return None
    pts, inks = [], []
    for loose, s, weight in ((plan.loose[0], t, 1.0 - t), (plan.loose[1], 1.0 - t, t)):
        if weight > 0.0 and len(loose.points):
            pts.append(loose.points + s * loose.shift)
            inks.append(loose.ink * np.float32(weight))
    if not pts:
        return None
    p = np.vstack(pts)
    inside = (p[:, 0] > -1) & (p[:, 0] < h) & (p[:, 1] > -1) & (p[:, 1] < w)
    if not inside.any():
        return None
    p, ink = p[inside], np.vstack(inks)[inside]
    lo = np.floor(p.min(0)).astype(int)
    hi = np.floor(p.max(0)).astype(int) + 2
    box = (max(0, lo[0]), max(0, lo[1]), min(h, hi[0]), min(w, hi[1]))
    return box, p, ink


def _splat(out: np.ndarray, win: tuple[int, int, int, int], points: np.ndarray, ink: np.ndarray) -> None:
    """Add ``ink`` (N, 3) at the subpixel ``points`` (row, col) to ``out`` (which covers
    ``win``), shared bilinearly between the four nearest pixels."""
    r0 = np.floor(points[:, 0]).astype(np.int64)
    c0 = np.floor(points[:, 1]).astype(np.int64)
    fr = (points[:, 0] - r0).astype(np.float32)
    fc = (points[:, 1] - c0).astype(np.float32)
    hh, ww = out.shape[:2]
    flat = out.reshape(-1, 3)
    for dr, dc, wgt in ((0, 0, (1 - fr) * (1 - fc)), (0, 1, (1 - fr) * fc), (1, 0, fr * (1 - fc)), (1, 1, fr * fc)):
        r = r0 + dr - win[0]
        c = c0 + dc - win[1]
        ok = (r >= 0) & (r < hh) & (c >= 0) & (c < ww)
        np.add.at(flat, r[ok] * ww + c[ok], ink[ok] * wgt[ok, None])
