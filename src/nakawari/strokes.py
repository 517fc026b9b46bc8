"""Stage 4: boundary strokes and their correspondence.

A stroke is the part of a drawn line that separates two adjacent closed areas (the
background counts as an area). :attr:`Labeling.filled` gives every line pixel to its
nearest area, so the boundary between two areas of ``filled`` runs down the middle of the
line between them. Each connected piece of that boundary is traced into an ordered
polyline -- the longest path through its minimum spanning tree, which drops the one-pixel
spurs that junctions leave -- and the line width along it is read from the distance
transform of the line mask.

Line pieces that bound no two areas (open wrinkle or fur lines) are traced from the line
skeleton and reported with ``regions == (i, i)``; they are never matched (the paper fails
on them; a later stage treats them).

Stroke ``l`` between areas ``(a, b)`` corresponds to stroke ``l'`` between ``(a', b')`` when
``a`` matches ``a'`` and ``b`` matches ``b'``. Where several strokes share one pair of areas
(a boundary cut into pieces), they are paired by the Hungarian method on the distance
between their mid points after the areas' mean motion.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import sparse
from scipy.optimize import linear_sum_assignment
from scipy.sparse import csgraph

from . import _cv
from .label import Labeling
from .match import Matching

__all__ = ["Stroke", "StrokeMatching", "match_strokes", "trace_strokes"]

_OFFSETS = ((0, 1), (1, -1), (1, 0), (1, 1))  # half of the 8-neighbourhood


@dataclass(frozen=True)
class Stroke:
    """An ordered polyline down the middle of a drawn line.

    Attributes
    ----------
    id : int
        1-based stroke id within its frame.
    regions : (int, int)
        The two areas it separates, smaller id first; ``(i, i)`` for an open stroke.
    points : (K, 2) float64
        Vertices (row, col) in drawing order.
    widths : (K,) float64
        Line width in px at each vertex.
    """

    id: int
    regions: tuple[int, int]
    points: np.ndarray
    widths: np.ndarray

    @property
    def is_open(self) -> bool:
        """True for a stroke that bounds no two areas."""
        return self.regions[0] == self.regions[1]

    @property
    def length(self) -> float:
        """Arc length in px."""
        return float(np.hypot(*np.diff(self.points, axis=0).T).sum()) if len(self.points) > 1 else 0.0


@dataclass(frozen=True)
class StrokeMatching:
    """Stroke correspondence: ``pairs`` (M, 2) of stroke ids (a, b), ``scores`` (M,)."""

    pairs: np.ndarray
    scores: np.ndarray


def _order_paths(coords: np.ndarray, groups: np.ndarray) -> list[np.ndarray]:
    """Split pixels into 8-connected pieces per group and order each along its longest
    MST path. Returns index arrays into ``coords``, one per piece."""
    n = len(coords)
    if n == 0:
        return []
    h = int(coords[:, 0].max()) + 3
    w = int(coords[:, 1].max()) + 3
    # hash (pixel, group) -> node
    key = (coords[:, 0].astype(np.int64) * w + coords[:, 1]) * (int(groups.max()) + 2) + groups
    order = np.argsort(key)
    skey = key[order]
    rows, cols, dist = [], [], []
    for dr, dc in _OFFSETS:
        nk = ((coords[:, 0] + dr).astype(np.int64) * w + (coords[:, 1] + dc)) * (int(groups.max()) + 2) + groups
        pos = np.searchsorted(skey, nk)
        pos = np.minimum(pos, n - 1)
        hit = skey[pos] == nk
        rows.append(np.flatnonzero(hit))
        cols.append(order[pos[hit]])
        dist.append(np.full(int(hit.sum()), np.hypot(dr, dc)))
    del h
    r = np.concatenate(rows)
    c = np.concatenate(cols)
    d = np.concatenate(dist)
    graph = sparse.coo_matrix((d, (r, c)), shape=(n, n)).tocsr()
    ncomp, comp = csgraph.connected_components(graph, directed=False)
    tree = csgraph.minimum_spanning_tree(graph)
    tree = tree + tree.T
    first = np.full(ncomp, -1)
    first[comp[::-1]] = np.arange(n)[::-1]
    d1 = csgraph.dijkstra(tree, directed=False, indices=first, min_only=True)
    far = _argmax_per(d1, comp, ncomp)
    d2, pred, src = csgraph.dijkstra(
        tree, directed=False, indices=far, min_only=True, return_predecessors=True
    )
    del src
    end = _argmax_per(d2, comp, ncomp)
    paths = []
    for k in range(ncomp):
        node = int(end[k])
        path = [node]
        while pred[node] >= 0:
            node = int(pred[node])
            path.append(node)
        paths.append(np.array(path[::-1], dtype=np.int64))
    return paths


def _argmax_per(values: np.ndarray, comp: np.ndarray, ncomp: int) -> np.ndarray:
    v = np.where(np.isfinite(values), values, -1.0)
    order = np.lexsort((-v, comp))
    firsts = np.searchsorted(comp[order], np.arange(ncomp))
    return order[firsts]


def trace_strokes(labeling: Labeling, *, min_length: int = 3, step: int = 2) -> tuple[Stroke, ...]:
    """Trace the strokes of a frame.

    Parameters
    ----------
    labeling : Labeling
        Output of :func:`nakawari.label.label_areas`.
    min_length : int
        Pieces with fewer pixels are dropped (the corners of junctions).
    step : int
        Keep every ``step``-th traced pixel as a vertex (the end points are always kept).

    Returns
    -------
    tuple of Stroke
        Boundary strokes sorted by (regions, first vertex), then open strokes.

    Examples
    --------
    One closed square outline: one stroke between the outside (1) and the inside (2).

    >>> from nakawari.label import label_areas
    >>> im = np.full((30, 30, 3), 255, np.uint8); im[5, 5:25] = im[24, 5:25] = 0
    >>> im[5:25, 5] = im[5:25, 24] = 0
    >>> s = trace_strokes(label_areas(im))
    >>> [(x.regions, len(x.points) > 10) for x in s]
    [((1, 2), True)]
    """
    filled = labeling.filled
    line = labeling.labels == 0
    half_width = _cv.distance_to_zero(line)
    # boundary pixels: a pixel of i next to a pixel of j > i (4-neighbourhood), kept on i's side
    a = filled
    coords_l, groups_l = [], []
    n1 = labeling.n + 1
    for sl_p, sl_q in (
        ((slice(None), slice(None, -1)), (slice(None), slice(1, None))),
        ((slice(None, -1), slice(None)), (slice(1, None), slice(None))),
        ((slice(None), slice(1, None)), (slice(None), slice(None, -1))),
        ((slice(1, None), slice(None)), (slice(None, -1), slice(None))),
    ):
        p, q = a[sl_p], a[sl_q]
        hit = p < q
        rr, cc = np.nonzero(hit)
        rr = rr + (sl_p[0].start or 0)
        cc = cc + (sl_p[1].start or 0)
        coords_l.append(np.stack([rr, cc], axis=1))
        groups_l.append(p[hit].astype(np.int64) * n1 + q[hit])
    coords = np.concatenate(coords_l)
    groups = np.concatenate(groups_l)
    uniq = np.unique(np.concatenate([coords, groups[:, None]], axis=1), axis=0)
    coords, groups = uniq[:, :2], uniq[:, 2]
    # open strokes: skeleton pixels far from every area boundary
    boundary = np.zeros(filled.shape, bool)
    boundary[coords[:, 0], coords[:, 1]] = True
    far = _cv.distance_to_zero(~boundary) > labeling.line_width + 1.5
    sk = labeling.skeleton & line & far
    orr, occ = np.nonzero(sk)
    open_groups = filled[orr, occ].astype(np.int64) * n1 + filled[orr, occ]
    all_coords = np.concatenate([coords, np.stack([orr, occ], axis=1)])
    all_groups = np.concatenate([groups, open_groups])
    is_open = np.concatenate([np.zeros(len(coords), bool), np.ones(len(orr), bool)])
    paths = _order_paths(all_coords, all_groups)
    raw = []
    for path in paths:
        if len(path) < min_length:
            continue
        g = int(all_groups[path[0]])
        i, j = g // n1, g % n1
        keep = np.arange(0, len(path), step)
        if keep[-1] != len(path) - 1:
            keep = np.append(keep, len(path) - 1)
        pts = all_coords[path[keep]].astype(np.float64)
        wid = np.maximum(1.0, 2.0 * half_width[pts[:, 0].astype(int), pts[:, 1].astype(int)] - 1.0)
        raw.append((bool(is_open[path[0]]), (i, j), tuple(pts[0].tolist()), pts, wid.astype(np.float64)))
    raw.sort(key=lambda t: (t[0], t[1], t[2]))
    return tuple(
        Stroke(id=k + 1, regions=(int(r[1][0]), int(r[1][1])), points=r[3], widths=r[4])
        for k, r in enumerate(raw)
    )


def match_strokes(
    strokes_a: tuple[Stroke, ...],
    strokes_b: tuple[Stroke, ...],
    matching: Matching,
    la: Labeling,
    lb: Labeling,
) -> StrokeMatching:
    """Derive the stroke correspondence from an area correspondence.

    Parameters
    ----------
    strokes_a, strokes_b : tuple of Stroke
        From :func:`trace_strokes`.
    matching : Matching
        The area correspondence.
    la, lb : Labeling
        The frames' labelings (for the areas' motion).

    Returns
    -------
    StrokeMatching
    """
    a2b = matching.a_to_b()
    score_of: dict[int, float] = {}
    for (a, _), s in zip(matching.pairs.tolist(), matching.scores.tolist()):
        score_of[a] = max(score_of.get(a, -np.inf), s)
    by_pair_b: dict[tuple[int, int], list[Stroke]] = {}
    for s in strokes_b:
        if not s.is_open:
            by_pair_b.setdefault(s.regions, []).append(s)
    by_pair_a: dict[tuple[int, int], list[Stroke]] = {}
    for s in strokes_a:
        if s.is_open:
            continue
        i, j = s.regions
        if a2b[i] == 0 or a2b[j] == 0 or a2b[i] == a2b[j]:
            continue
        key = (int(min(a2b[i], a2b[j])), int(max(a2b[i], a2b[j])))
        by_pair_a.setdefault(key, []).append(s)
    ca, cb = la.centroids, lb.centroids
    pairs, scores = [], []
    for key, sa_list in sorted(by_pair_a.items()):
        sb_list = by_pair_b.get(key, [])
        if not sb_list:
            continue
        i, j = sa_list[0].regions
        # the areas' mean motion; the background's centroid says nothing about a limb's
        moving = [k for k in (i, j) if k != la.background] or [i, j]
        shift = np.mean([cb[a2b[k] - 1] - ca[k - 1] for k in moving], axis=0)
        mid_a = np.array([s.points[len(s.points) // 2] + shift for s in sa_list])
        mid_b = np.array([s.points[len(s.points) // 2] for s in sb_list])
        cost = np.hypot(*(mid_a[:, None, :] - mid_b[None, :, :]).transpose(2, 0, 1))
        ra, rb = linear_sum_assignment(cost)
        pair_score = min(score_of.get(i, 0.0), score_of.get(j, 0.0))
        for x, y in zip(ra.tolist(), rb.tolist()):
            pairs.append((sa_list[x].id, sb_list[y].id))
            scores.append(pair_score)
    order = np.argsort(np.array([p[0] for p in pairs], dtype=np.int64), kind="stable")
    return StrokeMatching(
        pairs=np.array(pairs, dtype=np.int64).reshape(-1, 2)[order],
        scores=np.array(scores, dtype=np.float64)[order],
    )
