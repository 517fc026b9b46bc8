"""Dense optical flow between the keys, and where the stroke tracks should follow it.

The per-area rigid motions carry large articulated motion, which optical flow cannot
follow; but where the keys differ by a few pixels -- small motion, a stroke matched to the
wrong partner, a line the tracer split differently, an unmatched line -- the keys' own
pixels say more precisely where each vertex goes. :func:`key_flows` runs OpenCV's DIS flow
(medium preset) both ways between the grey keys; :func:`flow_ends` follows a vertex along
the forward flow and back along the backward flow, and the distance by which it misses its
start (the forward-backward error) says whether the flow can be trusted there: it is small
where both flows found the same line and large where the flow lost it (large motion,
occlusion). :func:`trust` turns that error into a weight in [0, 1], smoothed along the
stroke. :func:`loose_ink` is what of a key's ink no traced stroke carries (faint marks the
tracer left out), which the warp renderer moves along the flow itself, pixel by pixel.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

__all__ = ["FLOW_SIDE", "LooseInk", "flow_ends", "ink_ratio", "key_flows", "loose_ink", "sample", "trust"]

#: The flow runs on copies scaled to at most this many pixels on the long side.
FLOW_SIDE = 1024


def _grey(image: np.ndarray) -> np.ndarray:
    return cv2.cvtColor(np.ascontiguousarray(image), cv2.COLOR_RGB2GRAY)


def key_flows(image_a: np.ndarray, image_b: np.ndarray, *, side: int = FLOW_SIDE) -> tuple[np.ndarray, np.ndarray]:
    """DIS optical flow A -> B and B -> A.

    Parameters
    ----------
    image_a, image_b : (H, W, 3) uint8 RGB
        The keys, of the same size.
    side : int
        Longest side in px of the copies the flow runs on (larger keys are scaled down,
        the flow scaled back up).

    Returns
    -------
    f_ab, f_ba : (H, W, 2) float32
        Displacements (row, col): the content at pixel x of A is at x + f_ab[x] in B.
    """
    if image_a.shape != image_b.shape:
        raise ValueError(f"image_b: expected the shape of image_a {image_a.shape}, got {image_b.shape}")
    ga, gb = _grey(image_a), _grey(image_b)
    h, w = ga.shape
    scale = min(1.0, side / max(h, w))
    if scale < 1.0:
        size = (max(1, round(w * scale)), max(1, round(h * scale)))  # (x, y) at the cv call
        ga = cv2.resize(ga, size, interpolation=cv2.INTER_AREA)
        gb = cv2.resize(gb, size, interpolation=cv2.INTER_AREA)
    dis = cv2.DISOpticalFlow_create(cv2.DISOPTICAL_FLOW_PRESET_MEDIUM)
    out = []
    for src, dst in ((ga, gb), (gb, ga)):
        f = dis.calc(src, dst, None)  # (dx, dy)
        if scale < 1.0:
            f = cv2.resize(f, (w, h), interpolation=cv2.INTER_LINEAR) / np.float32(scale)
        out.append(np.ascontiguousarray(f[:, :, ::-1], dtype=np.float32))
    return out[0], out[1]


def sample(field: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Bilinear sample of an (H, W, C) field at (K, 2) (row, col) points -> (K, C) float64.

    >>> f = np.zeros((4, 4, 2), np.float32); f[:, 2] = (1.0, 2.0)
    >>> sample(f, np.array([[1.0, 1.5]])).tolist()
    [[0.5, 1.0]]
    """
    pts = np.asarray(points, np.float64).reshape(-1, 2)
    if len(pts) == 0:
        return np.zeros((0, field.shape[2]))
    mx = pts[:, 1].astype(np.float32).reshape(-1, 1)
    my = pts[:, 0].astype(np.float32).reshape(-1, 1)
    out = cv2.remap(np.ascontiguousarray(field, np.float32), mx, my, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    return out.reshape(len(pts), -1).astype(np.float64)


def flow_ends(points: np.ndarray, forward: np.ndarray, backward: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Where the forward flow takes ``points``, and the forward-backward error in px.

    Returns
    -------
    ends : (K, 2) float64
        ``x + forward(x)``.
    error : (K,) float64
        ``|end + backward(end) - x|``.
    """
    pts = np.asarray(points, np.float64).reshape(-1, 2)
    ends = pts + sample(forward, pts)
    back = ends + sample(backward, ends)
    return ends, np.hypot(*(back - pts).T)


def ink_ratio(own: np.ndarray, other: np.ndarray, points: np.ndarray, ends: np.ndarray) -> np.ndarray:
    """(K,) ink of the other key at ``ends`` over the own key's ink at ``points``.

    ``own`` and ``other`` are grey keys (float32); pass the other one's 3x3 minimum (cv2.erode)
    so that a flow end half a pixel off the line still finds it. The flow
    over blank paper is zero both ways, hence consistent: this is what says whether the line
    is really there in the other key.
    """
    ink_own = 255.0 - sample(own[:, :, None], points)[:, 0]
    ink_other = 255.0 - sample(other[:, :, None], ends)[:, 0]
    return ink_other / np.maximum(ink_own, 1.0)


def trust(error: np.ndarray, ratio: np.ndarray | None = None, *, good: float, bad: float, window: int = 7) -> np.ndarray:
    """Weight in [0, 1] of the flow at each vertex of a stroke.

    1 where the forward-backward ``error`` is at most ``good`` px, 0 from ``bad`` px on,
    linear between; times the same ramp on the :func:`ink_ratio` (0 up to 0.25, 1 from 0.5:
    the line must be there in the other key). Then a running minimum over ``window``
    vertices (a vertex is trusted only if its neighbours are) and a running mean over as
    many (no kinks where the weight changes).

    >>> trust(np.array([0.0, 0.0, 0.0, 5.0, 0.0, 0.0, 0.0]), good=1.0, bad=3.0, window=3).round(2).tolist()
    [1.0, 0.67, 0.33, 0.0, 0.33, 0.67, 1.0]
    """
    e = np.asarray(error, np.float64)
    if len(e) == 0:
        return e.copy()
    w = np.clip((bad - e) / max(bad - good, 1e-9), 0.0, 1.0)
    if ratio is not None:
        w = w * np.clip((np.asarray(ratio, np.float64) - 0.25) / 0.25, 0.0, 1.0)
    k = max(1, min(int(window), len(w)))
    if k > 1:
        lo, hi = k // 2, k - 1 - k // 2
        pad = np.pad(w, (lo, hi), mode="edge")
        w = np.lib.stride_tricks.sliding_window_view(pad, k).min(axis=1)
        pad = np.pad(w, (lo, hi), mode="edge")
        w = np.lib.stride_tricks.sliding_window_view(pad, k).mean(axis=1)
    return w


@dataclass(frozen=True)
class LooseInk:
    """The ink of a key that no traced stroke carries, pixel by pixel.

    Attributes
    ----------
    points : (N, 2) float64
        Pixel centres (row, col).
    ink : (N, 3) float32
        ``255 - value`` per channel.
    shift : (N, 2) float64
        Displacement to the other key: the optical flow where it is consistent both ways,
        0 elsewhere (the mark stays, and fades).
    """

    points: np.ndarray
    ink: np.ndarray
    shift: np.ndarray


def loose_ink(
    image: np.ndarray, strokes: tuple, forward: np.ndarray, backward: np.ndarray, *, margin: float = 2.0,
    floor: int = 24, tol: float = 3.0,
) -> LooseInk:
    """The ink of a key that no traced stroke carries: faint or tiny marks the tracer left.

    Pixels within half the local line width plus ``margin`` px of a stroke vertex are left
    out (the strokes' tracks carry them: the warp renderer's band), and so is ink below
    ``floor`` (paper noise). ``forward`` is the flow from this key to the other, ``backward``
    the other way; a mark follows it where the forward-backward error is under ``tol`` px.
    """
    h, w = image.shape[:2]
    image = np.ascontiguousarray(image, np.uint8)
    darkest = cv2.min(cv2.min(image[:, :, 0], image[:, :, 1]), image[:, :, 2])
    keep = darkest <= 255 - floor
    pts = [s.points for s in strokes if len(s.points)]
    if pts and keep.any():
        # the band the tracks carry: within half the local width + margin of a vertex
        p = np.vstack(pts)
        rad = np.concatenate([np.asarray(s.widths, np.float64) / 2.0 + margin for s in strokes if len(s.points)])
        reach = int(np.ceil(rad.max())) + 1
        r0, c0 = (max(0, int(v) - reach) for v in np.floor(p.min(0)))
        r1 = min(h, int(np.ceil(p[:, 0].max())) + reach + 1)
        c1 = min(w, int(np.ceil(p[:, 1].max())) + reach + 1)
        rr = np.clip(np.rint(p[:, 0]).astype(np.int64), r0, r1 - 1) - r0
        cc = np.clip(np.rint(p[:, 1]).astype(np.int64), c0, c1 - 1) - c0
        seeds = np.zeros((r1 - r0, c1 - c0), np.int64)
        seeds[rr, cc] = np.arange(1, len(p) + 1)
        core = seeds > 0
        dist, vor = cv2.distanceTransformWithLabels(
            (~core).astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_5, labelType=cv2.DIST_LABEL_PIXEL
        )
        nearest = seeds[core][vor - 1] - 1
        keep[r0:r1, c0:c1] &= dist > rad[nearest]
    rows, cols = np.nonzero(keep)
    points = np.column_stack([rows, cols]).astype(np.float64)
    ends, err = flow_ends(points, forward, backward)
    shift = np.where((err < tol)[:, None], ends - points, 0.0)
    return LooseInk(points=points, ink=(255 - image[rows, cols]).astype(np.float32), shift=shift)
