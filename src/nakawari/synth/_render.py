"""Rendering of ``synth`` part-id maps into anti-aliased line art, plus degradations.

A frame is described by a label map (part id per pixel, no lines) at 1x and at a
supersampling factor ``f``. Lines are the boundaries between different ids: a pixel
is on a boundary when a 4-neighbour carries another id. The ink of a supersampled
pixel at distance ``d`` (supersampled px) from the nearest boundary pixel is
``clip(w * f / 2 - d, 0, 1)``, which draws a line ``w`` px wide centred on the true
boundary; the ink is then box-averaged down to 1x. Every 1x boundary pixel is
additionally forced to at least half ink, so that no two 4- or 8-adjacent non-line
pixels carry different ids (the closed areas of the line art equal the parts).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from . import _geometry as g

__all__ = [
    "INK_COLOURS",
    "Item",
    "add_scan",
    "boundary_classes",
    "compose",
    "cut_gaps",
    "draw_inks",
    "fill_fragments",
    "jpeg",
    "line_mask",
    "paint",
    "stroke_pairs",
    "width_field",
]

#: RGB of the ink classes: 0 black outline, 1 blue shade line, 2 red highlight line.
INK_COLOURS: tuple[tuple[int, int, int], ...] = ((0, 0, 0), (0, 0, 255), (255, 0, 0))
_FORCED_INK = 0.52


@dataclass(frozen=True)
class Item:
    """One painting step: fill ``poly`` with ``pid``; for a shade part (``clip`` set),
    only inside the parent polygon ``clip`` and outside (or inside, if ``inside``) ``poly``."""

    pid: int
    poly: np.ndarray
    clip: np.ndarray | None = None
    inside: bool = False


def paint(items: list[Item], size: tuple[int, int], factor: int) -> np.ndarray:
    """Painter's algorithm: int32 label map at ``factor`` x ``size``, background id 1."""
    h, w = size
    labels = np.ones((h * factor, w * factor), dtype=np.int32)
    for it in items:
        if it.clip is None:
            g.fill_polygon(labels, it.poly, it.pid, factor)
            continue
        got = g.shade_mask(labels.shape, it.clip, it.poly, factor, inside=it.inside)
        if got is not None:
            sl, m = got
            # the parent was painted just before, so its polygon is all its own pixels
            labels[sl][m] = it.pid
    return labels


def boundary_classes(
    labels: np.ndarray, parent_of: np.ndarray, colour_of: np.ndarray
) -> list[np.ndarray]:
    """Boolean boundary masks per ink class (see :data:`INK_COLOURS`).

    A boundary between a shade part and its parent takes the shade part's colour
    class; every other boundary is black (class 0).
    """
    out = [np.zeros(labels.shape, dtype=bool) for _ in INK_COLOURS]
    for axis in (0, 1):
        a = labels[:-1, :] if axis == 0 else labels[:, :-1]
        b = labels[1:, :] if axis == 0 else labels[:, 1:]
        rr, cc = np.nonzero(a != b)
        x, y = a[rr, cc], b[rr, cc]
        cls = np.where(parent_of[x] == y, colour_of[x], np.where(parent_of[y] == x, colour_of[y], 0))
        dr, dc = (1, 0) if axis == 0 else (0, 1)
        for k in range(len(INK_COLOURS)):
            sel = cls == k
            if sel.any():
                out[k][rr[sel], cc[sel]] = True
                out[k][rr[sel] + dr, cc[sel] + dc] = True
    return out


def width_field(rng: np.random.Generator, size: tuple[int, int], *, lo: float, hi: float) -> np.ndarray:
    """Smooth random line-width multiplier in ``[lo, hi]`` (``(H, W)`` float32)."""
    h, w = size
    cell = 40.0
    gh, gw = int(math.ceil(h / cell)) + 2, int(math.ceil(w / cell)) + 2
    z = rng.standard_normal((gh, gw)).astype(np.float32)
    big = cv2.resize(z, (int((gw - 1) * cell), int((gh - 1) * cell)), interpolation=cv2.INTER_CUBIC)
    big = big[:h, :w]
    big = big / max(float(big.std()), 1e-6)
    mid = math.sqrt(lo * hi)
    return np.clip(mid * np.exp(0.35 * big), lo, hi).astype(np.float32)


def draw_inks(
    labels_ss: np.ndarray,
    labels: np.ndarray,
    factor: int,
    width: float,
    parent_of: np.ndarray,
    colour_of: np.ndarray,
    *,
    width_mult: np.ndarray | None = None,
    shade_width: float = 0.8,
) -> np.ndarray:
    """Ink coverage in ``[0, 1]`` per ink class, ``(K, H, W)`` float32 at 1x."""
    h, w = labels.shape
    f = factor
    inks = np.zeros((len(INK_COLOURS), h, w), dtype=np.float32)
    wmax = width * (1.0 if width_mult is None else float(width_mult.max()))
    margin = int(math.ceil(wmax * f / 2.0)) + 2
    for k, bmask in enumerate(boundary_classes(labels_ss, parent_of, colour_of)):
        rr, cc = np.nonzero(bmask)
        if rr.size == 0:
            continue
        # crop to the boundary's bounding box, aligned to whole 1x pixels
        r0 = max((int(rr.min()) - margin) // f, 0)
        c0 = max((int(cc.min()) - margin) // f, 0)
        r1 = min((int(rr.max()) + margin) // f + 1, h)
        c1 = min((int(cc.max()) + margin) // f + 1, w)
        crop = np.ascontiguousarray(~bmask[r0 * f : r1 * f, c0 * f : c1 * f]).astype(np.uint8)
        d = cv2.distanceTransform(crop, cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
        half = width * f / 2.0 * (shade_width if k else 1.0)
        if width_mult is None:
            ink = np.clip(half - d, 0.0, 1.0)
        else:
            wm = width_mult[r0:r1, c0:c1]
            if f > 1:
                wm = np.repeat(np.repeat(wm, f, axis=0), f, axis=1)
            ink = np.clip(half * wm - d, 0.0, 1.0)
        if f > 1:
            ink = ink.reshape(r1 - r0, f, c1 - c0, f).mean(axis=(1, 3))
        inks[k, r0:r1, c0:c1] = ink
    for k, bmask in enumerate(boundary_classes(labels, parent_of, colour_of)):
        np.maximum(inks[k], np.where(bmask, _FORCED_INK, 0.0).astype(np.float32), out=inks[k])
    return inks


def fill_fragments(inks: np.ndarray, *, min_area: int) -> int:
    """Fill closed areas (4-connected) below ``min_area`` px with black ink, in place.

    Returns the number of areas filled.
    """
    free = (~line_mask(inks)).astype(np.uint8)
    n, lab, stats, _ = cv2.connectedComponentsWithStats(free, connectivity=4)
    small = np.nonzero(stats[1:, cv2.CC_STAT_AREA] < min_area)[0] + 1
    if small.size:
        sel = np.zeros(n, dtype=bool)
        sel[small] = True
        inks[0][sel[lab]] = 1.0
    return int(small.size)


def cut_gaps(
    inks: np.ndarray, labels: np.ndarray, rng: np.random.Generator, *, width: float, count: int
) -> int:
    """Erase ``count`` short gaps (1-4 px along the stroke) from ``inks``, in place.

    Gaps are only placed on simple strokes (exactly two ids within the window), across
    the whole line width. Returns the number of gaps cut.
    """
    h, w = labels.shape
    bnd = np.zeros(labels.shape, dtype=bool)
    dv = labels[:-1, :] != labels[1:, :]
    dh = labels[:, :-1] != labels[:, 1:]
    bnd[:-1, :] |= dv
    bnd[1:, :] |= dv
    bnd[:, :-1] |= dh
    bnd[:, 1:] |= dh
    rr, cc = np.nonzero(bnd)
    if rr.size == 0:
        return 0
    rad = int(math.ceil(width / 2.0)) + 4
    order = rng.permutation(rr.size)
    cut = 0
    for idx in order[: count * 8]:
        if cut >= count:
            break
        r, c = int(rr[idx]), int(cc[idx])
        if r < rad or c < rad or r >= h - rad or c >= w - rad:
            continue
        win = labels[r - rad : r + rad + 1, c - rad : c + rad + 1]
        if np.unique(win).size != 2:
            continue
        br, bc = np.nonzero(bnd[r - rad : r + rad + 1, c - rad : c + rad + 1])
        pts = np.stack([br, bc], axis=1).astype(np.float64) - rad
        cov = pts.T @ pts
        _, evecs = np.linalg.eigh(cov)
        t = evecs[:, 1]  # stroke tangent
        length = rng.uniform(1.0, 4.0)
        yy, xx = np.mgrid[-rad : rad + 1, -rad : rad + 1].astype(np.float64)
        along = np.abs(yy * t[0] + xx * t[1])
        across = np.abs(-yy * t[1] + xx * t[0])
        keep = np.clip(along - length / 2.0 + 0.5, 0.0, 1.0)
        keep = np.where(across <= width / 2.0 + 2.5, keep, 1.0).astype(np.float32)
        inks[:, r - rad : r + rad + 1, c - rad : c + rad + 1] *= keep
        cut += 1
    return cut


def compose(inks: np.ndarray) -> np.ndarray:
    """RGB uint8 of the inks over white: coloured lines first, black on top."""
    rgb = np.full(inks.shape[1:] + (3,), 255.0, dtype=np.float32)
    for k in range(len(INK_COLOURS) - 1, -1, -1):
        ink = inks[k][:, :, None]
        if not ink.any():
            continue
        col = np.asarray(INK_COLOURS[k], dtype=np.float32)
        rgb = rgb * (1.0 - ink) + col * ink
    return np.clip(np.rint(rgb), 0, 255).astype(np.uint8)


def line_mask(inks: np.ndarray) -> np.ndarray:
    """Pixels whose clean intensity ``rint(255 * (1 - ink))`` is below 128."""
    total = inks.max(axis=0)
    return np.rint(255.0 * (1.0 - total)) < 128.0


def add_scan(rgb: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Paper tone with a slight gradient, greyish ink, slight blur and gaussian noise."""
    h, w = rgb.shape[:2]
    base = rng.uniform(236.0, 249.0)
    tone = np.array([base, base - rng.uniform(0.0, 4.0), base - rng.uniform(3.0, 10.0)], np.float32)
    phi = rng.uniform(0.0, 2.0 * math.pi)
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    grad = ((yy / max(h, 1) - 0.5) * math.sin(phi) + (xx / max(w, 1) - 0.5) * math.cos(phi))
    grad *= rng.uniform(6.0, 14.0)
    x = rgb.astype(np.float32) / 255.0
    lift = rng.uniform(15.0, 40.0)
    out = x * (tone[None, None, :] + grad[:, :, None]) + (1.0 - x) * lift
    out = cv2.GaussianBlur(out, (0, 0), rng.uniform(0.4, 0.7))
    out += rng.normal(0.0, rng.uniform(2.0, 5.0), size=out.shape).astype(np.float32)
    return np.clip(np.rint(out), 0, 255).astype(np.uint8)


def jpeg(rgb: np.ndarray, quality: int) -> np.ndarray:
    """Encode as JPEG at ``quality`` and decode again (in memory)."""
    ok, buf = cv2.imencode(".jpg", np.ascontiguousarray(rgb[:, :, ::-1]), [cv2.IMWRITE_JPEG_QUALITY, int(quality)])
    if not ok:  # pragma: no cover - OpenCV always encodes a uint8 BGR image
        raise RuntimeError("cv2.imencode failed")
    dec = cv2.imdecode(buf, cv2.IMREAD_COLOR)
    return np.ascontiguousarray(dec[:, :, ::-1])


def stroke_pairs(parts: np.ndarray, *, max_gap: float = 5.0) -> frozenset[tuple[int, int]]:
    """Pairs ``(p, q)``, ``0 < p < q``, of parts that face each other across a line.

    Every line pixel (id 0) is given the id of its nearest non-line pixel; two parts are
    adjacent where these regions touch and the two parts are at most about ``max_gap``
    px apart there. Parts separated by a line of width ``w`` are found with ``max_gap``
    about ``w + 2``; two parts touching directly (no line between) are adjacent too.

    Examples
    --------
    >>> import numpy as np
    >>> parts = np.array([[2, 2, 0, 0, 3, 3, 0, 0, 0, 0, 0, 0, 4]])
    >>> sorted(stroke_pairs(parts))
    [(2, 3)]
    >>> sorted(stroke_pairs(parts, max_gap=8.0))
    [(2, 3), (3, 4)]
    """
    a = np.asarray(parts)
    if a.ndim != 2 or not np.issubdtype(a.dtype, np.integer):
        raise ValueError(f"parts: expected a 2-D integer array, got {a.dtype} {a.shape}")
    line = a == 0
    if line.all():
        return frozenset()
    if line.any():
        dist, lab = cv2.distanceTransformWithLabels(
            line.astype(np.uint8), cv2.DIST_L2, 5, labelType=cv2.DIST_LABEL_PIXEL
        )
        free = ~line
        lut = np.zeros(int(lab.max()) + 1, dtype=np.int64)
        lut[lab[free]] = a[free]
        filled = lut[lab]
    else:
        dist = np.zeros(a.shape, dtype=np.float32)
        filled = a.astype(np.int64)
    top = int(filled.max()) + 1
    codes: list[np.ndarray] = []
    for x, y, dx, dy in (
        (filled[:-1, :], filled[1:, :], dist[:-1, :], dist[1:, :]),
        (filled[:, :-1], filled[:, 1:], dist[:, :-1], dist[:, 1:]),
    ):
        sel = (x != y) & (dx + dy + 1.0 <= max_gap)
        lo = np.minimum(x[sel], y[sel])
        hi = np.maximum(x[sel], y[sel])
        codes.append(np.unique(lo * top + hi))
    u = np.unique(np.concatenate(codes))
    return frozenset((int(c // top), int(c % top)) for c in u)
