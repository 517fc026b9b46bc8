"""Per-area motion from A to B, and its interpolation on arcs.

Estimation
----------
Each matched area pair (a, b), the background excepted, gets a similarity transform
``x_B = s R(theta) x_A + t`` fitted to the matched strokes that bound it: every vertex of
a stroke of A may only be paired with a vertex of *its own* partner stroke in B (a
nearest-neighbour search in which the pair index is an extra, far-apart coordinate). The
fit starts from the centroid translation at 16 rotations and keeps the best, then runs a
robust ICP (Cauchy weights, Umeyama's closed form). Areas are fitted largest first, and
each one is also fitted from the rotation of its already fitted neighbour with the longest
shared boundary; that fit is kept unless another fits clearly better (by 0.25 x tol, and at
least 0.75 px: a vertex a pixel apart from its partner misses it by up to half that), so a
symmetric shape (a mouth, a button, a pupil: an ellipse fits as well upside down) turns
with what surrounds it instead of by a spurious half turn. An area without matched strokes
uses all its boundary strokes. Scale is clamped to [0.8, 1.25].

Interpolation
-------------
Areas form an articulation tree: adjacent matched areas are linked with a cost equal to
how far apart the two areas' motions carry their shared boundary (small at a joint, where
both move the boundary alike), and the minimum spanning tree of that graph is rooted at the
largest area of each connected piece. The root moves its centroid in a straight line while
rotating and scaling about it; every other area moves with its parent plus its own motion
*relative to the parent*, interpolated along the exponential map (a rotation about the
relative motion's fixed point -- the joint, for a rotating limb). A forearm then swings on an
arc about the elbow while the elbow swings about the shoulder, instead of cutting across.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import sparse
from scipy.sparse import csgraph
from scipy.spatial import cKDTree

__all__ = ["AreaMotions", "apply", "estimate_motions", "fit_similarity", "interpolate_similarity"]

_FAR = 1.0e5  # coordinate separation between stroke pairs in the constrained NN search
_STARTS = 1  # ICP runs from the best initial rotations
_MAX_POINTS = 150  # vertices of A used per area (B keeps all, as the target)
_PRIOR_MARGIN = 0.25  # x tol: how much better than the neighbour's rotation another must fit
_PRIOR_SLACK = 0.75  # px, at least (vertices a pixel apart miss each other by up to half that)


def apply(m: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Apply a 2x3 affine matrix to (K, 2) (row, col) points."""
    return points @ m[:, :2].T + m[:, 2]


def _h(m: np.ndarray) -> np.ndarray:
    out = np.eye(3)
    out[:2] = m
    return out


def _inverse(m: np.ndarray) -> np.ndarray:
    return np.linalg.inv(_h(m))[:2]


def _compose(m1: np.ndarray, m2: np.ndarray) -> np.ndarray:
    """``m1 o m2`` (apply m2 first)."""
    return (_h(m1) @ _h(m2))[:2]


def _similarity(theta: float, scale: float, shift: np.ndarray) -> np.ndarray:
    c, s = np.cos(theta) * scale, np.sin(theta) * scale
    return np.array([[c, -s, shift[0]], [s, c, shift[1]]], dtype=np.float64)


def _params(m: np.ndarray) -> tuple[float, float]:
    """(theta, scale) of a similarity matrix."""
    return float(np.arctan2(m[1, 0], m[0, 0])), float(np.hypot(m[0, 0], m[1, 0]))


def fit_similarity(
    p: np.ndarray, q: np.ndarray, w: np.ndarray | None = None, *, scale_range: tuple[float, float] = (0.8, 1.25)
) -> np.ndarray:
    """Weighted least-squares similarity (Umeyama) taking points ``p`` onto ``q``.

    Returns a 2x3 matrix on (row, col). The scale is clamped to ``scale_range``.

    >>> p = np.array([[0.0, 0.0], [0.0, 10.0], [5.0, 0.0]])
    >>> m = fit_similarity(p, p @ np.array([[0.0, 1.0], [-1.0, 0.0]]) + [3.0, 4.0])
    >>> np.round(m, 6).tolist()
    [[0.0, -1.0, 3.0], [1.0, 0.0, 4.0]]
    """
    w = np.ones(len(p)) if w is None else np.asarray(w, np.float64)
    sw = w.sum()
    mp = (w[:, None] * p).sum(0) / sw
    mq = (w[:, None] * q).sum(0) / sw
    x, y = p - mp, q - mq
    a = (w * (x * y).sum(1)).sum()
    b = (w * (x[:, 0] * y[:, 1] - x[:, 1] * y[:, 0])).sum()
    var = (w * (x * x).sum(1)).sum()
    theta = float(np.arctan2(b, a))
    scale = float(np.hypot(a, b) / var) if var > 1e-12 else 1.0
    scale = float(np.clip(scale, *scale_range))
    r = _similarity(theta, scale, np.zeros(2))[:, :2]
    return np.hstack([r, (mq - r @ mp)[:, None]])


def interpolate_similarity(m: np.ndarray, t: float, *, pivot: np.ndarray | None = None) -> np.ndarray:
    """Similarity ``m`` taken a fraction ``t`` of the way from the identity.

    With ``pivot`` the pivot point moves in a straight line to ``m(pivot)`` while the rest
    rotates and scales about it. Without, along the exponential map: a rotation and scaling
    about the fixed point of ``m`` (a pure translation when there is none).

    A quarter turn about (0, 0), halfway, is an eighth turn about (0, 0):

    >>> m = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0]])
    >>> np.round(apply(interpolate_similarity(m, 0.5), np.array([[10.0, 0.0]])), 3).tolist()
    [[7.071, 7.071]]
    """
    theta, scale = _params(m)
    st = scale**t
    if pivot is not None:
        pivot = np.asarray(pivot, np.float64)
        moved = apply(m, pivot[None])[0]
        centre = pivot + t * (moved - pivot)
        r = _similarity(t * theta, st, np.zeros(2))[:, :2]
        return np.hstack([r, (centre - r @ pivot)[:, None]])
    a = np.eye(2) - m[:, :2]
    if abs(np.linalg.det(a)) < 1e-10:
        return np.array([[1.0, 0.0, t * m[0, 2]], [0.0, 1.0, t * m[1, 2]]])
    fixed = np.linalg.solve(a, m[:, 2])
    r = _similarity(t * theta, st, np.zeros(2))[:, :2]
    return np.hstack([r, (fixed - r @ fixed)[:, None]])


@dataclass(frozen=True)
class AreaMotions:
    """Motions of the matched areas of A, and their articulation tree.

    Attributes
    ----------
    areas : (n,) int64
        Area ids in A with a motion, increasing.
    partners : (n,) int64
        Their partners in B.
    matrices : (n, 2, 3) float64
        Similarity A -> B on (row, col).
    residual : (n,) float64
        Robust mean distance in px of the fit.
    parent : (n,) int64
        Index of the parent in the articulation tree, -1 for a root.
    order : (n,) int64
        Indices with every parent before its children.
    pivots : (n, 2) float64
        Centroid (row, col) in A of each area (the pivot of a root).
    """

    areas: np.ndarray
    partners: np.ndarray
    matrices: np.ndarray
    residual: np.ndarray
    parent: np.ndarray
    order: np.ndarray
    pivots: np.ndarray

    def index(self, area: int) -> int:
        """Index of A area ``area`` in :attr:`areas`, -1 if it has no motion."""
        k = int(np.searchsorted(self.areas, area))
        return k if k < len(self.areas) and int(self.areas[k]) == area else -1

    def at(self, t: float) -> np.ndarray:
        """(n, 2, 3) motions from A to time ``t`` (identity at 0, :attr:`matrices` at 1)."""
        out = np.zeros_like(self.matrices)
        for k in self.order.tolist():
            p = int(self.parent[k])
            if p < 0:
                out[k] = interpolate_similarity(self.matrices[k], t, pivot=self.pivots[k])
            else:
                rel = _compose(_inverse(self.matrices[p]), self.matrices[k])
                out[k] = _compose(out[p], interpolate_similarity(rel, t))
        return out


def _empty() -> AreaMotions:
    z = np.zeros(0, np.int64)
    return AreaMotions(z, z, np.zeros((0, 2, 3)), np.zeros(0), z, z, np.zeros((0, 2)))


def _fit_area(
    p: np.ndarray,
    pg: np.ndarray,
    q: np.ndarray,
    qg: np.ndarray,
    ca: np.ndarray,
    cb: np.ndarray,
    tol: float,
    prior: np.ndarray | None = None,
) -> tuple[np.ndarray, float]:
    tree = cKDTree(np.column_stack([q, qg * _FAR]))
    pz = pg * _FAR
    cap = 6.0 * tol

    def dist(m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        d, j = tree.query(np.column_stack([apply(m, p), pz]), k=1)
        return np.minimum(d, _FAR / 2), j

    few = np.column_stack([p, pz])[:: max(1, len(p) // 48)]

    def start(theta: float, scale: float = 1.0) -> tuple[float, np.ndarray]:
        r = _similarity(theta, scale, np.zeros(2))[:, :2]
        m = np.hstack([r, (cb - r @ ca)[:, None]])
        d = tree.query(np.column_stack([apply(m, few[:, :2]), few[:, 2]]), k=1)[0]
        return float(np.minimum(d, cap).mean()), m

    starts = []
    for k, theta in enumerate(np.arange(16) * (np.pi / 8)):
        cost0, m = start(float(theta))
        starts.append((cost0, k, m))
    starts.sort(key=lambda x: (x[0], x[1]))
    best, best_cost = starts[0][2], np.inf
    for cost0, _, m in starts[:_STARTS]:
        m, cost = _icp(p, q, m, dist, max(tol, 3.0 * cost0), tol, cap)
        if cost < best_cost - 1e-9:
            best, best_cost = m, cost
    turn = abs((_params(best)[0] - _params(prior)[0] + np.pi) % (2 * np.pi) - np.pi) if prior is not None else 0.0
    if prior is not None and turn > np.pi / 8:
        # a symmetric shape (a circle, an ellipse) fits as well at other rotations: keep the
        # rotation of its neighbour unless another one fits clearly better
        cost0, m = start(*_params(prior))
        m, cost = _icp(p, q, m, dist, max(tol, 3.0 * cost0), tol, cap)
        if cost <= best_cost + max(_PRIOR_SLACK, _PRIOR_MARGIN * tol):
            best, best_cost = m, cost
    return best, best_cost


def _icp(p: np.ndarray, q: np.ndarray, m: np.ndarray, dist, sigma: float, tol: float, cap: float) -> tuple[np.ndarray, float]:
    """Robust ICP (Cauchy weights, shrinking scale) from ``m``; returns it and its cost."""
    for _ in range(30):
        d, j = dist(m)
        w = 1.0 / (1.0 + (d / sigma) ** 2)
        new = fit_similarity(p, q[j], w)
        moved = float(np.abs(apply(new, p) - apply(m, p)).max())
        m = new
        sigma = max(tol, 0.7 * sigma)
        if moved < 0.05 and sigma <= tol:
            break
    d, _ = dist(m)
    return m, float(np.minimum(d, cap).mean())


def estimate_motions(
    strokes_a: tuple,
    strokes_b: tuple,
    stroke_pairs: np.ndarray,
    area_pairs: dict[int, int],
    *,
    centroids_a: np.ndarray,
    centroids_b: np.ndarray,
    areas_a: np.ndarray,
    adjacency_a: np.ndarray,
    background_a: int,
    tol: float = 2.0,
) -> AreaMotions:
    """Estimate the motion of every matched area and build the articulation tree.

    Parameters
    ----------
    strokes_a, strokes_b : tuple of Stroke
        The frames' strokes (``strokes[k].id == k + 1``).
    stroke_pairs : (M, 2) int
        Matched stroke ids (a, b).
    area_pairs : dict
        A area id -> B area id for the matched areas.
    centroids_a, centroids_b : (n, 2)
        Area centroids (row, col), index k for area k + 1.
    areas_a : (n_a,)
        Pixel count of each area of A.
    adjacency_a : (E, 3)
        Rows (i, j, length) of adjacent areas in A.
    background_a : int
        The background area of A, which gets no motion.
    tol : float
        Distance scale in px (about the line width).

    Returns
    -------
    AreaMotions
    """
    by_id_a = {s.id: s for s in strokes_a}
    by_id_b = {s.id: s for s in strokes_b}
    groups: dict[int, list[tuple[np.ndarray, np.ndarray]]] = {}
    for ka, kb in np.asarray(stroke_pairs, np.int64).reshape(-1, 2).tolist():
        sa, sb = by_id_a[ka], by_id_b[kb]
        for r in set(sa.regions):
            if r != background_a and r in area_pairs:
                groups.setdefault(r, []).append((sa.points, sb.points))
    # largest areas first, each starting from its best-fitted neighbour's rotation
    size_a = np.asarray(areas_a, np.float64)
    neighbours: dict[int, list[tuple[int, int]]] = {}
    for i, j, length in np.asarray(adjacency_a, np.int64).reshape(-1, 3).tolist():
        neighbours.setdefault(i, []).append((length, j))
        neighbours.setdefault(j, []).append((length, i))
    fitted: dict[int, tuple[int, np.ndarray, float]] = {}
    for a in sorted((a for a in area_pairs if a != background_a), key=lambda a: (-size_a[a - 1], a)):
        b = area_pairs[a]
        pairs = groups.get(a)
        if not pairs:
            pa = [s.points for s in strokes_a if a in s.regions]
            pb = [s.points for s in strokes_b if b in s.regions]
            if not pa or not pb:
                continue
            pairs = [(np.vstack(pa), np.vstack(pb))]
        thin = max(1, sum(len(x) for x, _ in pairs) // _MAX_POINTS)
        pairs = [(x[::thin], y) for x, y in pairs]
        p = np.vstack([x for x, _ in pairs])
        q = np.vstack([y for _, y in pairs])
        if len(p) < 3 or len(q) < 3:
            continue
        pg = np.concatenate([np.full(len(x), k, np.float64) for k, (x, _) in enumerate(pairs)])
        qg = np.concatenate([np.full(len(y), k, np.float64) for k, (_, y) in enumerate(pairs)])
        near = sorted((-length, j) for length, j in neighbours.get(a, []) if j in fitted)
        prior = fitted[near[0][1]][1] if near else None
        m, r = _fit_area(p, pg, q, qg, centroids_a[a - 1], centroids_b[b - 1], tol, prior)
        fitted[a] = (b, m, r)
    ids = sorted(fitted)
    partners = [fitted[a][0] for a in ids]
    mats = [fitted[a][1] for a in ids]
    res = [fitted[a][2] for a in ids]
    if not ids:
        return _empty()
    areas = np.array(ids, np.int64)
    matrices = np.array(mats)
    n = len(areas)
    index = {a: k for k, a in enumerate(ids)}
    # articulation graph: cost = mean distance between the two motions of the shared boundary
    shared: dict[tuple[int, int], list[np.ndarray]] = {}
    for s in strokes_a:
        i, j = s.regions
        if i != j and i in index and j in index:
            shared.setdefault((i, j), []).append(s.points)
    rows, cols, cost = [], [], []
    for i, j, _ in np.asarray(adjacency_a, np.int64).reshape(-1, 3).tolist():
        if i not in index or j not in index:
            continue
        pts = shared.get((min(i, j), max(i, j)))
        if pts is None:
            continue
        x = np.vstack(pts)
        ki, kj = index[i], index[j]
        d = float(np.hypot(*(apply(matrices[ki], x) - apply(matrices[kj], x)).T).mean())
        rows.append(ki)
        cols.append(kj)
        cost.append(d + 1e-3)
    graph = sparse.coo_matrix((cost, (rows, cols)), shape=(n, n)).tocsr()
    tree = csgraph.minimum_spanning_tree(graph)
    tree = tree + tree.T
    ncomp, comp = csgraph.connected_components(tree, directed=False)
    size = np.asarray(areas_a, np.float64)[areas - 1]
    parent = np.full(n, -1, np.int64)
    order: list[int] = []
    for c in range(ncomp):
        members = np.flatnonzero(comp == c)
        root = int(members[np.lexsort((members, -size[members]))[0]])
        nodes, pred = csgraph.breadth_first_order(tree, root, directed=False, return_predecessors=True)
        order.extend(nodes.tolist())
        for v in nodes.tolist():
            if v != root:
                parent[v] = int(pred[v])
    return AreaMotions(
        areas=areas,
        partners=np.array(partners, np.int64),
        matrices=matrices,
        residual=np.array(res),
        parent=parent,
        order=np.array(order, np.int64),
        pivots=np.asarray(centroids_a, np.float64)[areas - 1],
    )
