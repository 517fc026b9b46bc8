"""Stage 2: depth context -- which of two adjacent areas is in front.

Following the paper, line intersections (junctions) are found, a circle of radius
``r = sqrt(2 * (image area - background area) / 10000)`` is put on each, and the share of
each area inside the circle is measured. At a T-junction the occluding area fills about
half of the circle and the two occluded areas a quarter each, so of two adjacent areas
meeting at a junction the one with the larger share is taken to be in front. The votes of
all junctions are summed in a weighted directed graph; its net edge weights give a
relation "i is in front of j" with a confidence in [0, 1].

Junctions are skeleton pixels of the line drawing whose ring of 8 neighbours holds three
or more runs of line pixels (crossing number >= 3), grouped when they touch.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from . import _cv
from .label import Labeling

__all__ = ["DepthOrder", "estimate_depth", "find_junctions", "junction_radius"]


@dataclass(frozen=True)
class DepthOrder:
    """The depth context of one frame.

    Attributes
    ----------
    front : (K, 2) int64
        Rows ``(i, j)``: area ``i`` is in front of area ``j``.
    confidence : (K,) float64
        Net share of the votes for that order, in (0, 1].
    junctions : (J, 2) float64
        Junction centres (row, col).
    radius : float
        Radius in px of the circles put on the junctions.
    """

    front: np.ndarray
    confidence: np.ndarray
    junctions: np.ndarray
    radius: float

    def relation(self, i: int, j: int) -> int:
        """+1 if ``i`` is in front of ``j``, -1 if behind, 0 if unknown."""
        return self._table().get((i, j), 0)

    def _table(self) -> dict[tuple[int, int], int]:
        table = self.__dict__.get("_cache")
        if table is None:
            table = {}
            for i, j in self.front.tolist():
                table[(i, j)] = 1
                table[(j, i)] = -1
            object.__setattr__(self, "_cache", table)
        return table


def find_junctions(line: np.ndarray, *, skeleton: np.ndarray | None = None) -> np.ndarray:
    """Centres (row, col) of the junctions of a boolean line mask, as (J, 2) float64.

    >>> m = np.zeros((21, 21), bool); m[10, :] = True; m[:10, 10] = True  # a T
    >>> find_junctions(m).round().tolist()
    [[10.0, 10.0]]
    """
    if not line.any():
        return np.zeros((0, 2))
    sk = _cv.skeleton(line) if skeleton is None else skeleton
    junction = sk & (_cv.crossing_number(sk) >= 3)
    if not junction.any():
        return np.zeros((0, 2))
    grown = cv2.dilate(junction.astype(np.uint8), np.ones((3, 3), np.uint8))
    n, _, _, cents = cv2.connectedComponentsWithStats(grown, connectivity=8)
    return cents[1:, ::-1].astype(np.float64)  # OpenCV gives (x, y)


def junction_radius(labeling: Labeling) -> float:
    """The paper's circle radius ``sqrt(2 * (image area - background area) / 10000)``."""
    h, w = labeling.labels.shape
    bg = labeling.regions[labeling.background - 1].area
    return float(np.sqrt(2.0 * max(h * w - bg, 0) / 10000.0))


def estimate_depth(labeling: Labeling) -> DepthOrder:
    """Estimate which of each two adjacent areas is in front, from junction shares.

    Parameters
    ----------
    labeling : Labeling
        Output of :func:`nakawari.label.label_areas`.

    Returns
    -------
    DepthOrder

    Examples
    --------
    A disc (area 3) lying over the edge of a rectangle (area 2) on a background (1):
    at both T-junctions the disc fills half of the circle, so it is in front of both.

    >>> from nakawari.label import label_areas
    >>> im = np.full((120, 160, 3), 255, np.uint8)
    >>> _ = cv2.rectangle(im, (20, 20), (80, 100), (0, 0, 0), 2)
    >>> _ = cv2.circle(im, (80, 60), 25, (255, 255, 255), -1)
    >>> _ = cv2.circle(im, (80, 60), 25, (0, 0, 0), 2)
    >>> lab = label_areas(im)
    >>> d = estimate_depth(lab)
    >>> disc = int(lab.filled[60, 80]); rect = int(lab.filled[60, 40]); bg = lab.background
    >>> d.relation(disc, rect), d.relation(disc, bg), d.relation(rect, disc)
    (1, 1, -1)
    """
    line = labeling.labels == 0
    junctions = find_junctions(line, skeleton=labeling.skeleton)
    radius = max(junction_radius(labeling), 2.0 * labeling.line_width + 1.0)
    net: dict[tuple[int, int], float] = {}
    total: dict[tuple[int, int], float] = {}
    adjacent = {(int(i), int(j)) for i, j, _ in labeling.adjacency.tolist()}
    h, w = line.shape
    rr = int(np.ceil(radius))
    yy, xx = np.mgrid[-rr : rr + 1, -rr : rr + 1]
    disc = (yy**2 + xx**2) <= radius**2
    for r0, c0 in np.round(junctions).astype(int).tolist():
        top, left = r0 - rr, c0 - rr
        win = labeling.filled[max(0, top) : r0 + rr + 1, max(0, left) : c0 + rr + 1]
        mask = disc[max(0, -top) : max(0, -top) + win.shape[0], max(0, -left) : max(0, -left) + win.shape[1]]
        ids, counts = np.unique(win[mask], return_counts=True)
        if len(ids) < 2:
            continue
        shares = counts / counts.sum()
        for a in range(len(ids)):
            for b in range(a + 1, len(ids)):
                i, j = int(ids[a]), int(ids[b])
                if (i, j) not in adjacent:
                    continue
                diff = float(shares[a] - shares[b])
                net[(i, j)] = net.get((i, j), 0.0) + diff
                total[(i, j)] = total.get((i, j), 0.0) + abs(diff)
    front, conf = [], []
    for (i, j) in sorted(net):
        if net[(i, j)] == 0 or total[(i, j)] <= 0:
            continue
        front.append((i, j) if net[(i, j)] > 0 else (j, i))
        conf.append(abs(net[(i, j)]) / total[(i, j)])
    return DepthOrder(
        front=np.array(front, dtype=np.int64).reshape(-1, 2),
        confidence=np.array(conf, dtype=np.float64),
        junctions=junctions,
        radius=radius,
    )
