"""Raster inbetweens made by warping the keys' own pixels along the stroke tracks.

Re-drawing the strokes (:func:`render_frame`) loses what the tracer does not keep: the
exact line edges, texture, tiny marks. Here every pixel near a stroke at time t takes the
displacement of the nearest track vertex (a Voronoi partition of the vertices at t, from
OpenCV's labelled distance transform) and samples key A at ``x - (v_t - v_A)`` and key B at
``x - (v_t - v_B)``. The two are mixed by their ink (darkness per channel): a matched stroke
with weights ``1 - t`` and ``t``, an unmatched one from its own key only, times its opacity
(fade, hold or hide, as for the strokes). Pixels farther than half the local line width
plus 2 px from every vertex are paper.
"""

from __future__ import annotations

import cv2
import numpy as np

from .. import _cv
from ._interp import UNMATCHED, Inbetweening, opacity, track_positions

__all__ = ["warp_frame"]


def warp_frame(
    plan: Inbetweening,
    t: float,
    image_a: np.ndarray,
    image_b: np.ndarray,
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
    image_a, image_b : (H, W, 3) uint8
        The keys (RGB), of the plan's size.
    unmatched : str
        One of :data:`UNMATCHED`.
    background : (int, int, int)
        RGB of the paper.

    Returns
    -------
    (H, W, 3) uint8 RGB
    """
    h, w = plan.shape
    for name, im in (("image_a", image_a), ("image_b", image_b)):
        if im.shape != (h, w, 3) or im.dtype != np.uint8:
            raise ValueError(f"{name}: expected ({h}, {w}, 3) uint8, got {im.shape} {im.dtype}")
    if unmatched not in UNMATCHED:
        raise ValueError(f"unmatched: expected one of {', '.join(UNMATCHED)}, got {unmatched!r}")
    t = float(t)
    out = np.empty((h, w, 3), np.uint8)
    out[:] = np.asarray(background, np.uint8)
    pos, da, db, wa, wb, rad = [], [], [], [], [], []
    for tr, x in zip(plan.tracks, track_positions(plan, t)):
        op = opacity(tr.kind, t, unmatched)
        if op <= 0.0 or len(x) == 0:
            continue
        n = len(x)
        pos.append(x)
        da.append(x - tr.points_a)
        db.append(x - tr.points_b)
        if tr.kind == "matched":
            wa.append(np.full(n, 1.0 - t))
            wb.append(np.full(n, t))
        elif tr.kind == "a_only":
            wa.append(np.full(n, op))
            wb.append(np.zeros(n))
        else:
            wa.append(np.zeros(n))
            wb.append(np.full(n, op))
        rad.append(np.maximum(tr.widths_a, tr.widths_b) / 2.0 + 2.0)
    if not pos:
        return out
    p = np.vstack(pos)
    da, db = np.vstack(da), np.vstack(db)
    wa, wb, rad = np.concatenate(wa), np.concatenate(wb), np.concatenate(rad)
    pad = int(np.ceil(rad.max())) + 1
    r0, c0 = (max(0, int(v) - pad) for v in np.floor(p.min(0)))
    r1 = min(h, int(np.ceil(p[:, 0].max())) + pad + 1)
    c1 = min(w, int(np.ceil(p[:, 1].max())) + pad + 1)
    if r0 >= r1 or c0 >= c1:
        return out
    rr = np.clip(np.rint(p[:, 0]).astype(np.int64), r0, r1 - 1) - r0
    cc = np.clip(np.rint(p[:, 1]).astype(np.int64), c0, c1 - 1) - c0
    seeds = np.zeros((r1 - r0, c1 - c0), np.int64)
    # where several vertices fall on one pixel, the first track (lowest index) wins
    order = np.arange(len(p))[::-1]
    seeds[rr[order], cc[order]] = order + 1
    dist, nearest = _cv.nearest_core(seeds > 0, seeds)
    v = nearest - 1
    band = dist <= rad[v]
    gr, gc = np.mgrid[r0:r1, c0:c1].astype(np.float32)
    ink = np.zeros((r1 - r0, c1 - c0, 3), np.float32)
    for image, disp, weight in ((image_a, da, wa), (image_b, db, wb)):
        src_r = (gr - disp[v, 0].astype(np.float32))
        src_c = (gc - disp[v, 1].astype(np.float32))
        sample = cv2.remap(image, src_c, src_r, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)  # (x, y) maps
        ink += (255.0 - sample.astype(np.float32)) * weight[v].astype(np.float32)[:, :, None]
    paper = np.asarray(background, np.float32)
    value = np.clip(np.rint(paper - ink), 0, 255).astype(np.uint8)
    sub = out[r0:r1, c0:c1]
    sub[band] = value[band]
    return out
