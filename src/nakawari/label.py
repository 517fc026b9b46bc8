"""Stage 1: label the closed areas of a keyframe and build its region graph.

The paper's recipe (preset ``"paper"``) is: grayscale, 5x5 median, binarize at 220,
connected-component labeling. The ``"default"`` preset keeps that skeleton but makes it
work on production line art:

* the line width is estimated first and the median filter is scaled to it, so 1-2 px
  lines survive (a 5x5 median erases them);
* a pixel is a line pixel when its *darkest channel* is below the threshold, so blue and
  red colour lines (shade and highlight boundaries) count as lines, not only black ones;
* gaps in the lines up to ``max_gap`` px (default 32) are closed by trapped-ball
  filling (see :func:`close_gaps`), and specks under ``min_area`` px become line.

Label maps use 0 for line pixels and 1..n for closed areas. Every line pixel is also
given to its nearest area in :attr:`Labeling.filled`, which splits each drawn line down
its middle; the boundaries of ``filled`` are the strokes of :mod:`nakawari.strokes`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import cv2
import numpy as np
from scipy import ndimage as ndi
from scipy import sparse
from scipy.sparse import csgraph

from . import _cv

__all__ = [
    "DARK",
    "PRESETS",
    "LabelParams",
    "Labeling",
    "Region",
    "close_gaps",
    "estimate_line_width",
    "label_areas",
    "line_mask",
]


@dataclass(frozen=True)
class LabelParams:
    """Options of :func:`label_areas`. Use :data:`PRESETS` for the named presets.

    Attributes
    ----------
    threshold : int
        A pixel is a line pixel when its value is below this (0-255).
    channel : {"gray", "darkest"}
        ``"gray"`` thresholds the luminance (the paper); ``"darkest"`` thresholds the
        darkest of R, G, B, so saturated colour lines count as lines.
    median : int or "auto"
        Median filter kernel size (odd, 1 = none), or ``"auto"`` to scale it to the
        estimated line width: the largest odd size not above the width, at most 5.
    max_gap : float or "auto"
        Widest gap in a line that is closed, in px; 0 disables gap closing. ``"auto"``
        is 32 px (a trapped ball of radius 16).
    min_area : int
        Closed areas smaller than this many pixels become line pixels (noise, specks).
    """

    threshold: int = 220
    channel: Literal["gray", "darkest"] = "darkest"
    median: int | Literal["auto"] = "auto"
    max_gap: float | Literal["auto"] = "auto"
    min_area: int = 4

    def __post_init__(self) -> None:
        if not 0 < self.threshold <= 255:
            raise ValueError(f"threshold: expected 1..255, got {self.threshold!r}")
        if self.channel not in ("gray", "darkest"):
            raise ValueError(f"channel: expected 'gray' or 'darkest', got {self.channel!r}")
        if self.median != "auto" and (
            not isinstance(self.median, int) or self.median < 1 or self.median % 2 == 0
        ):
            raise ValueError(f"median: expected an odd int >= 1 or 'auto', got {self.median!r}")
        if self.max_gap != "auto" and not (
            isinstance(self.max_gap, (int, float)) and self.max_gap >= 0
        ):
            raise ValueError(f"max_gap: expected a number >= 0 or 'auto', got {self.max_gap!r}")
        if self.min_area < 0:
            raise ValueError(f"min_area: expected >= 0, got {self.min_area!r}")


#: Named presets. ``paper`` is exactly the paper's constants.
PRESETS: dict[str, LabelParams] = {
    "paper": LabelParams(threshold=220, channel="gray", median=5, max_gap=0, min_area=0),
    "default": LabelParams(),
}


@dataclass(frozen=True)
class Region:
    """One closed area. Coordinates are (row, col); ``bbox`` is (row0, col0, row1, col1),
    end-exclusive; ``color`` is the mean RGB of its pixels in the input image."""

    id: int
    area: int
    centroid: tuple[float, float]
    bbox: tuple[int, int, int, int]
    color: tuple[float, float, float]
    is_background: bool


@dataclass(frozen=True)
class Labeling:
    """The closed areas of one frame and their region graph.

    Attributes
    ----------
    labels : (H, W) int32
        Area id per pixel, 0 on line pixels.
    filled : (H, W) int32
        ``labels`` with every line pixel given to its nearest area.
    line_width : float
        Estimated width of the drawn lines in px.
    regions : tuple of Region
        ``regions[k]`` has id ``k + 1``.
    adjacency : (E, 3) int64
        Rows ``(i, j, length)`` with ``i < j``: areas ``i`` and ``j`` share a boundary of
        ``length`` pixel edges in ``filled``.
    background : int
        Id of the background area (touches the greatest share of the image border).
    skeleton : (H, W) bool
        One-pixel skeleton of the line mask (shared by depth and strokes).
    """

    labels: np.ndarray
    filled: np.ndarray
    line_width: float
    regions: tuple[Region, ...]
    adjacency: np.ndarray
    background: int
    skeleton: np.ndarray
    params: LabelParams = field(default_factory=LabelParams)

    @property
    def n(self) -> int:
        """Number of closed areas."""
        return len(self.regions)

    @property
    def areas(self) -> np.ndarray:
        """(n,) pixel counts, index k for area k + 1."""
        return np.array([r.area for r in self.regions], dtype=np.int64)

    @property
    def centroids(self) -> np.ndarray:
        """(n, 2) centroids (row, col), index k for area k + 1."""
        return np.array([r.centroid for r in self.regions], dtype=np.float64).reshape(-1, 2)

    def neighbours(self, i: int) -> np.ndarray:
        """Ids of the areas adjacent to area ``i``."""
        a = self.adjacency
        return np.concatenate([a[a[:, 0] == i, 1], a[a[:, 1] == i, 0]])

    def angle(self, i: int, j: int) -> float:
        """Angle in degrees [0, 360) of the vector from the centroid of ``i`` to that of
        ``j``, measured from the +col axis towards -row (counter-clockwise on screen)."""
        ci, cj = self.regions[i - 1].centroid, self.regions[j - 1].centroid
        return float(np.degrees(np.arctan2(ci[0] - cj[0], cj[1] - ci[1])) % 360.0)


def _gray(image: np.ndarray, channel: str) -> np.ndarray:
    if image.ndim == 2:
        return image.astype(np.uint8, copy=False)
    if channel == "gray":
        return cv2.cvtColor(image, cv2.COLOR_RGB2GRAY)
    return image.min(axis=2)


def estimate_line_width(line: np.ndarray) -> float:
    """Estimate the typical width in px of the lines in a boolean line mask.

    The width at a skeleton pixel is ``2 * d - 1`` where ``d`` is its distance to the
    nearest non-line pixel; the estimate is the median over the skeleton. (The ridge of
    the distance transform, which needs no thinning, reads anti-aliased 3 px lines as
    3 px instead of 1.8 px here, which picks a 3x3 median that costs 2% of colour-transfer
    accuracy on the synthetic cuts: measured, so the skeleton stays.)

    >>> m = np.zeros((20, 20), bool); m[:, 8:11] = True
    >>> estimate_line_width(m)
    3.0
    """
    if not line.any():
        return 0.0
    dist = _cv.distance_to_zero(line)
    sk = _cv.skeleton(line)
    vals = dist[sk] if sk.any() else dist[line]
    return float(max(1.0, np.round(2.0 * np.median(vals) - 1.0, 1)))


#: Pixels with every channel below this are always line pixels, whatever their hue.
DARK = 96


def line_mask(image: np.ndarray, params: LabelParams) -> tuple[np.ndarray, float]:
    """Binarize a keyframe into line pixels, with the median scaled to the line width.

    With ``channel="darkest"``, a pixel whose darkest channel is below the threshold is a
    line pixel when it is dark (every channel below :data:`DARK`) or when it belongs to a thin
    structure: coloured lines are thin, the fills of an already coloured keyframe are not,
    and a morphological opening with a disc of twice the line width tells them apart.

    Returns the boolean mask and the estimated line width.
    """
    gray = _gray(image, params.channel)
    colour = params.channel == "darkest" and image.ndim == 3
    dark = image.max(axis=2) < DARK if colour else None
    if params.median == "auto":
        raw = gray < params.threshold
        # estimate the width on the black lines when there are enough of them: the fills
        # of a coloured keyframe would pass for very wide lines
        base = dark if dark is not None and dark.sum() > 0.2 * raw.sum() else raw
        width = estimate_line_width(base)
        k = int(min(5, max(1, width)))
        k = k if k % 2 == 1 else k - 1
    else:
        k = params.median
    if k > 1:
        gray = cv2.medianBlur(gray, k)
    line = gray < params.threshold
    if params.median != "auto":
        width = estimate_line_width(line)
    if colour:
        coloured = line & ~dark
        if coloured.any():
            r = max(2, int(round(2 * width)))
            disc = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * r + 1, 2 * r + 1))
            fill = cv2.morphologyEx(coloured.astype(np.uint8), cv2.MORPH_OPEN, disc) > 0
            if fill.any():
                # grow the fills back over their own anti-aliased rims, not over lines
                fill = cv2.dilate(fill.astype(np.uint8), np.ones((3, 3), np.uint8)) > 0
                line = line & ~(fill & coloured)
    return line, width


def close_gaps(
    line: np.ndarray, *, max_gap: float, skeleton: np.ndarray | None = None
) -> np.ndarray:
    """Label the areas between lines so that gaps up to ``max_gap`` px do not leak.

    This is trapped-ball filling, done with distance transforms instead of a ball that is
    moved pixel by pixel (which takes ~20 s per 1600x1000 frame). With ball radius
    ``R = max_gap / 2``:

    1. every free (non-line, unlabelled) pixel farther than ``R`` from any wall is a
       *core* pixel; each 4-connected component of the core is a new fragment;
    2. a fragment grows back over every free pixel within ``R`` of its core, i.e. over
       all the places a ball of radius ``R`` rolling in its core can reach. A ball cannot
       pass a gap narrower than ``2 R``, so the gap is not crossed;
    3. steps 1-2 repeat on the still unlabelled pixels with ``R`` halved, down to 1, so
       small and thin areas get fragments of their own; what is left after that becomes
       fragments of its own;
    4. a fragment that touches one made at the same or a larger radius directly
       (no line between them) along at least 5% of its perimeter is a corner the ball
       could not reach, and is merged into it;
    5. a connected area that no line end touches cannot have leaked through a gap, so
       it is kept whole instead of being cut into fragments at its narrow necks.

    Parameters
    ----------
    line : (H, W) bool
        Line pixels.
    max_gap : float
        Widest gap in a line that is closed, in px (the ball's diameter).
    skeleton : (H, W) bool, optional
        The skeleton of ``line`` if already computed.

    Returns
    -------
    (H, W) int32
        Area ids 1..n in raster order of their first pixel, 0 on lines.

    Examples
    --------
    A square outline with a 4 px gap splits into an inside and an outside:

    >>> m = np.zeros((40, 40), bool)
    >>> m[5, 5:35] = m[34, 5:35] = m[5:35, 5] = m[5:35, 34] = True
    >>> m[5, 18:22] = False
    >>> lab = close_gaps(m, max_gap=8)
    >>> int(lab.max()), int(lab[20, 20] != lab[1, 1])
    (2, 1)
    """
    # An area that no line end touches cannot have leaked through a gap: it is kept
    # whole, so narrow necks of closed areas are not cut. Only areas open to a line end
    # are filled with balls, inside the bounding box of those areas.
    _, plain = cv2.connectedComponents((~line).astype(np.uint8), connectivity=4, ltype=cv2.CV_32S)
    skeleton = _cv.skeleton(line) if skeleton is None else skeleton
    near_end = cv2.dilate(_line_ends(skeleton).astype(np.uint8), np.ones((5, 5), np.uint8)) > 0
    open_ids = np.unique(plain[near_end & (plain > 0)])
    is_open = np.isin(plain, open_ids) & (plain > 0)
    merged = np.where(plain > 0, plain, 0).astype(np.int64)
    if is_open.any():
        rows, cols = np.nonzero(is_open)
        box = (slice(rows.min(), rows.max() + 1), slice(cols.min(), cols.max() + 1))
        balls = _trapped_ball(~is_open[box], max_gap)
        offset = int(plain.max()) + 1
        region = merged[box]
        inside = is_open[box]
        region[inside] = balls[inside] + offset
        return _consecutive(merged)
    return merged  # connected components are numbered in raster order already


def _trapped_ball(walls: np.ndarray, max_gap: float) -> np.ndarray:
    """Steps 1-4 of :func:`close_gaps` on the free (non-wall) pixels."""
    out = np.zeros(walls.shape, np.int32)
    radii: list[float] = [np.inf]  # radius at which each fragment was made; 0 = wall
    r = max(0, int(max_gap // 2))
    while True:
        free = (~walls) & (out == 0)
        if not free.any():
            break
        core = _cv.distance_to_zero(free) > r if r >= 1 else free
        if core.any():
            n, comp = cv2.connectedComponents(
                core.astype(np.uint8), connectivity=4, ltype=cv2.CV_32S
            )
            if r >= 1:
                near, grown = _cv.nearest_core(core, comp)
                take = free & (near <= r + 0.5)
            else:
                grown, take = comp, core
            out[take] = grown[take] + (len(radii) - 1)
            radii += [float(r)] * (n - 1)
        if r < 1:
            break
        r //= 2
    return _merge_fragments(out, np.array(radii), 0.05)


def _line_ends(skeleton: np.ndarray) -> np.ndarray:
    """End points of a line skeleton (crossing number 1)."""
    return skeleton & (_cv.crossing_number(skeleton) == 1)


def _merge_fragments(lab: np.ndarray, radii: np.ndarray, fraction: float) -> np.ndarray:
    """Merge each fragment into the larger-radius fragment it touches directly along at
    least ``fraction`` of its perimeter (a corner the ball could not reach)."""
    n = len(radii) - 1
    a = np.concatenate([lab[:, :-1].ravel(), lab[:-1, :].ravel()]).astype(np.int64)
    b = np.concatenate([lab[:, 1:].ravel(), lab[1:, :].ravel()]).astype(np.int64)
    ch = a != b
    a, b = a[ch], b[ch]
    perimeter = np.bincount(a, minlength=n + 1) + np.bincount(b, minlength=n + 1)
    direct = (a > 0) & (b > 0)
    lo, hi = np.minimum(a[direct], b[direct]), np.maximum(a[direct], b[direct])
    keys, counts = np.unique(lo * (n + 1) + hi, return_counts=True)
    best: dict[int, tuple[int, int]] = {}
    for i, j, c in zip((keys // (n + 1)).tolist(), (keys % (n + 1)).tolist(), counts.tolist()):
        for s, t in ((i, j), (j, i)):
            if radii[t] >= radii[s] and c > best.get(s, (0, 0))[0]:
                best[s] = (c, t)
    parent = np.arange(n + 1)

    def find(x: int) -> int:
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    for s in sorted(best, key=lambda k: (radii[k], k)):
        c, t = best[s]
        if c >= fraction * perimeter[s]:
            parent[find(s)] = find(t)
    root = np.array([find(x) for x in range(n + 1)])
    return root[lab]


def _consecutive(lab: np.ndarray) -> np.ndarray:
    """Renumber a label map to 1..n in raster order of first pixel, keeping 0."""
    flat = lab.ravel()
    ids, first = np.unique(flat, return_index=True)
    order = ids[np.argsort(first)]
    order = order[order != 0]
    remap = np.zeros(int(lab.max()) + 1, np.int32)
    remap[order] = np.arange(1, len(order) + 1, dtype=np.int32)
    return remap[lab]


def _gap(params: LabelParams) -> float:
    return 32.0 if params.max_gap == "auto" else float(params.max_gap)


def label_areas(image: np.ndarray, *, params: LabelParams | None = None) -> Labeling:
    """Label the closed areas of a keyframe and build its region graph.

    Parameters
    ----------
    image : (H, W, 3) uint8 RGB or (H, W) uint8 grey
        The keyframe, lines dark on a light ground.
    params : LabelParams, optional
        Defaults to ``PRESETS["default"]``.

    Returns
    -------
    Labeling

    Raises
    ------
    ValueError
        If the image is empty, or has no line pixels or nothing but line pixels.

    Examples
    --------
    A circle drawn inside a frame gives three areas: outside, ring-shaped middle, disc.

    >>> im = np.full((40, 40, 3), 255, np.uint8)
    >>> _ = cv2.rectangle(im, (2, 2), (37, 37), (0, 0, 0), 1)
    >>> _ = cv2.circle(im, (20, 20), 8, (0, 0, 0), 1)
    >>> lab = label_areas(im)
    >>> lab.n, lab.regions[lab.background - 1].is_background
    (3, True)
    >>> [int(x) for x in lab.adjacency[:, :2].ravel()]
    [1, 2, 2, 3]
    """
    params = params if params is not None else PRESETS["default"]
    image = np.asarray(image)
    if image.ndim not in (2, 3) or image.size == 0 or image.dtype != np.uint8:
        raise ValueError(
            f"image: expected a non-empty (H, W) or (H, W, 3) uint8 array, "
            f"got {image.dtype} {image.shape}"
        )
    if image.ndim == 3 and image.shape[2] != 3:
        raise ValueError(f"image: expected 3 channels (RGB), got {image.shape[2]}")
    line, width = line_mask(image, params)
    if not line.any():
        raise ValueError("image: no line pixels (the image is blank at this threshold)")
    if line.all():
        raise ValueError("image: no closed areas (the image is all line at this threshold)")
    skeleton = _cv.skeleton(line)
    gap = _gap(params)
    if gap > 0:
        raw = close_gaps(line, max_gap=gap, skeleton=skeleton)
    else:
        raw = cv2.connectedComponents((~line).astype(np.uint8), connectivity=4, ltype=cv2.CV_32S)[1]
    n = int(raw.max())
    sizes = np.bincount(raw.ravel(), minlength=n + 1)
    keep = sizes >= max(1, params.min_area)
    keep[0] = False
    if not keep.any():
        raise ValueError(
            f"image: no closed area of at least min_area={params.min_area} px"
        )
    remap = np.zeros(n + 1, dtype=np.int32)
    remap[keep] = np.arange(1, int(keep.sum()) + 1, dtype=np.int32)
    labels = remap[raw]
    filled = _cv.nearest_label(labels)
    regions, background = _regions(image, labels, filled)
    adjacency = _adjacency(filled, len(regions))
    return Labeling(
        labels=labels,
        filled=filled,
        line_width=width,
        regions=regions,
        adjacency=adjacency,
        background=background,
        skeleton=skeleton,
        params=params,
    )


def _regions(
    image: np.ndarray, labels: np.ndarray, filled: np.ndarray
) -> tuple[tuple[Region, ...], int]:
    n = int(labels.max())
    flat = labels.ravel()
    rgb = image.reshape(-1, 3) if image.ndim == 3 else np.repeat(image.reshape(-1, 1), 3, 1)
    counts = np.bincount(flat, minlength=n + 1)[1:].astype(np.float64)
    rows, cols = np.indices(labels.shape)
    rsum = np.bincount(flat, weights=rows.ravel(), minlength=n + 1)[1:]
    csum = np.bincount(flat, weights=cols.ravel(), minlength=n + 1)[1:]
    colors = np.stack(
        [np.bincount(flat, weights=rgb[:, c], minlength=n + 1)[1:] for c in range(3)], axis=1
    ) / counts[:, None]
    boxes = ndi.find_objects(labels)
    border = np.concatenate([filled[0], filled[-1], filled[1:-1, 0], filled[1:-1, -1]])
    touch = np.bincount(border, minlength=n + 1)[1:]
    background = int(np.argmax(touch)) + 1
    regions = tuple(
        Region(
            id=k + 1,
            area=int(counts[k]),
            centroid=(float(rsum[k] / counts[k]), float(csum[k] / counts[k])),
            bbox=(boxes[k][0].start, boxes[k][1].start, boxes[k][0].stop, boxes[k][1].stop),
            color=(float(colors[k, 0]), float(colors[k, 1]), float(colors[k, 2])),
            is_background=(k + 1 == background),
        )
        for k in range(n)
    )
    return regions, background


def _adjacency(filled: np.ndarray, n: int) -> np.ndarray:
    """Shared boundary lengths between areas of ``filled``, as (i, j, length) rows."""
    a = np.concatenate([filled[:, :-1].ravel(), filled[:-1, :].ravel()]).astype(np.int64)
    b = np.concatenate([filled[:, 1:].ravel(), filled[1:, :].ravel()]).astype(np.int64)
    diff = a != b
    lo, hi = np.minimum(a[diff], b[diff]), np.maximum(a[diff], b[diff])
    keys, counts = np.unique(lo * (n + 1) + hi, return_counts=True)
    return np.stack([keys // (n + 1), keys % (n + 1), counts], axis=1).astype(np.int64).reshape(-1, 3)
