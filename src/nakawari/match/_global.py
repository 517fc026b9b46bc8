"""The default matcher, ``motion``: global assignment with motion-compensated position.

Why not the paper's greedy propagation: one wrong seed spreads its error to the
neighbours, and AKAZE is a weak descriptor for flat line art. This matcher instead

1. estimates the global motion A -> B (a similarity transform, from the AKAZE matches
   with RANSAC; from the foreground's centroid and size when there are too few), so
   frames that are shifted, cropped or scaled differently line up;
2. scores every pair of areas by a cost built from position after motion, size, shape
   (elongation, fill of the bounding box), colour, overlap of the motion-warped label
   maps, and AKAZE matches (all precomputed in :class:`MotionFeatures`);
3. solves a one-to-one assignment with a "no match" option of fixed cost (Hungarian
   method on the matrix augmented with dummy rows and columns), so areas that appear or
   vanish are reported as unmatched instead of being forced into a wrong pair;
4. refines: each area's expected position is moved by the displacement of its matched
   neighbours (weighted by shared boundary length), which follows articulated motion --
   a rotating forearm drags its hand along -- and the assignment is solved again;
5. adds many-to-one pairs where an area left without partner overlaps, after its
   neighbours' motion, the partner of an area of the other frame with the same colour
   (an area split in two by an occluder in one frame only).

User constraints fix forced pairs, forbid pairs and remove "no match" areas before the
assignment, and their displacement feeds the neighbours' expectation in step 4. The
features are computed once; re-solving costs a few assignments of n x n.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from scipy import sparse
from scipy.optimize import linear_sum_assignment

from ..label import Labeling
from ._types import Constraints, Matching

__all__ = ["MotionFeatures", "MotionParams", "motion_features", "motion_match"]

_BIG = 1e6
#: Optical flow runs on copies scaled to at most this many pixels on the long side.
FLOW_SIDE = 1024


@dataclass(frozen=True)
class MotionParams:
    """Weights of the ``motion`` matcher's cost (each term is a squared z-score).

    Attributes
    ----------
    sigma_position : float
        Position error, in units of the pair's mean radius (sqrt of area) plus 2% of the
        drawing's size, that costs 1/2.
    sigma_size : float
        Log area ratio that costs 1/2.
    sigma_shape : float
        Difference of shape descriptors that costs 1/2.
    sigma_colour : float
        Mean RGB distance / 255 that costs 1/2.
    overlap_weight : float
        Bonus per unit of IoU of the warped label maps.
    feature_weight : float
        Bonus per log(1 + AKAZE matches).
    no_match_cost : float
        Cost of leaving an area unmatched.
    iterations : int
        Refinement rounds with neighbour motion and context.
    context_weight : float
        Bonus for a pair (i, j) per unit share of i's boundary whose neighbours are
        matched to neighbours of j (the connection cue of the paper, made global).
    contour_weight : float
        Bonus per unit of outline agreement after the motion (see ``_contour_agreement``).
    """

    sigma_position: float = 1.0
    sigma_size: float = 0.5
    sigma_shape: float = 0.5
    sigma_colour: float = 0.12
    overlap_weight: float = 6.0
    feature_weight: float = 0.5
    no_match_cost: float = 10.0
    iterations: int = 3
    context_weight: float = 4.0
    contour_weight: float = 4.0

    def __post_init__(self) -> None:
        for name in ("sigma_position", "sigma_size", "sigma_shape", "sigma_colour", "no_match_cost"):
            if getattr(self, name) <= 0:
                raise ValueError(f"{name}: expected > 0, got {getattr(self, name)!r}")
        if self.iterations < 0:
            raise ValueError(f"iterations: expected >= 0, got {self.iterations!r}")


@dataclass(frozen=True)
class MotionFeatures:
    """Everything the ``motion`` matcher needs, computed once per pair of frames.

    Attributes
    ----------
    motion : (2, 3) float64
        Global similarity transform taking (row, col, 1) of A to B.
    unary : (n_a, n_b) float64
        Position-free part of the cost (size, shape, colour, overlap, features).
    centroids_a, centroids_b : (n, 2)
        Area centroids.
    radius_a, radius_b : (n,)
        sqrt(area) of each area.
    overlap_b : (n_a, n_b) float64
        Share of each area of B covered by each warped area of A.
    neighbours_a : tuple of (ids, weights)
        Adjacency lists with shared boundary lengths (index k for area k + 1).
    scale : float
        Length unit for positions: 2% of the drawing's size (px).
    background_a, background_b : int
    """

    motion: np.ndarray
    unary: np.ndarray
    centroids_a: np.ndarray
    centroids_b: np.ndarray
    radius_a: np.ndarray
    radius_b: np.ndarray
    overlap_b: np.ndarray
    contour: np.ndarray
    neighbours_a: tuple[tuple[np.ndarray, np.ndarray], ...]
    boundary_share_a: sparse.csr_matrix
    adjacent_b: sparse.csr_matrix
    scale: float
    background_a: int
    background_b: int
    pixels_a: np.ndarray
    pixel_ids_a: np.ndarray
    pixel_flow_a: np.ndarray
    flow_centroids_a: np.ndarray
    labels_b: np.ndarray
    pixel_weight: float


def _shape(lab: Labeling) -> np.ndarray:
    """(n, 2) rotation-invariant shape descriptors: log elongation, bbox fill.

    Moments are taken on a grid of about 250,000 pixels (enough for the descriptors).
    """
    step = int(np.clip(np.sqrt(lab.labels.size / 250_000), 1, 4))
    sub = lab.labels[::step, ::step]
    flat = sub.ravel()
    n = lab.n
    rows, cols = np.indices(sub.shape)
    cnt = np.maximum(np.bincount(flat, minlength=n + 1)[1:].astype(np.float64), 1)
    r, c = rows.ravel().astype(np.float64), cols.ravel().astype(np.float64)
    mr = np.bincount(flat, weights=r, minlength=n + 1)[1:] / cnt
    mc = np.bincount(flat, weights=c, minlength=n + 1)[1:] / cnt
    rr = np.bincount(flat, weights=r * r, minlength=n + 1)[1:] / cnt - mr**2
    cc = np.bincount(flat, weights=c * c, minlength=n + 1)[1:] / cnt - mc**2
    rc = np.bincount(flat, weights=r * c, minlength=n + 1)[1:] / cnt - mr * mc
    tr, det = rr + cc, rr * cc - rc**2
    disc = np.sqrt(np.maximum(tr**2 / 4 - det, 0))
    l1, l2 = tr / 2 + disc + 0.1, np.maximum(tr / 2 - disc, 0) + 0.1
    elong = 0.5 * np.log(l1 / l2)
    boxes = np.array([(r_.bbox[2] - r_.bbox[0]) * (r_.bbox[3] - r_.bbox[1]) for r_ in lab.regions], np.float64)
    fill = cnt * step * step / np.maximum(boxes, 1)
    return np.stack([elong, fill * 2.0], axis=1)


def _neighbours(lab: Labeling) -> tuple[tuple[np.ndarray, np.ndarray], ...]:
    ids: list[list[int]] = [[] for _ in range(lab.n)]
    wts: list[list[float]] = [[] for _ in range(lab.n)]
    for i, j, length in lab.adjacency.tolist():
        ids[i - 1].append(j)
        wts[i - 1].append(float(length))
        ids[j - 1].append(i)
        wts[j - 1].append(float(length))
    return tuple((np.array(a, np.int64), np.array(w, np.float64)) for a, w in zip(ids, wts))


def _adjacency_matrix(lab: Labeling, *, normalise: bool) -> sparse.csr_matrix:
    """(n, n) adjacency; rows normalised to shares of each area's boundary, or binary."""
    n = lab.n
    if len(lab.adjacency) == 0:
        return sparse.csr_matrix((n, n))
    i, j, w = (lab.adjacency[:, k] for k in range(3))
    rows = np.concatenate([i, j]) - 1
    cols = np.concatenate([j, i]) - 1
    vals = np.concatenate([w, w]).astype(np.float64) if normalise else np.ones(2 * len(i))
    m = sparse.coo_matrix((vals, (rows, cols)), shape=(n, n)).tocsr()
    if normalise:
        total = np.asarray(m.sum(axis=1)).ravel()
        m = sparse.diags(1.0 / np.maximum(total, 1e-9)) @ m
    return m.tocsr()


def _context(mf: MotionFeatures, pairs: list[tuple[int, int]], n_b: int) -> np.ndarray:
    """(n_a, n_b): share of the boundary of area i of A whose neighbour is matched to a
    neighbour of area j of B."""
    n_a = mf.boundary_share_a.shape[0]
    if not pairs:
        return np.zeros((n_a, n_b))
    r, c = zip(*pairs)
    assign = sparse.coo_matrix((np.ones(len(pairs)), (r, c)), shape=(n_a, n_b)).tocsr()
    return np.asarray((mf.boundary_share_a @ assign @ mf.adjacent_b).todense())


def _global_motion(la: Labeling, lb: Labeling, point_pairs: np.ndarray) -> np.ndarray:
    """Similarity transform (2x3, row-col) from AKAZE matches, or from the foregrounds."""
    if len(point_pairs) >= 8:
        src = point_pairs[:, 1::-1].astype(np.float32)  # (x, y) = (col, row) at the cv edge
        dst = point_pairs[:, 3:1:-1].astype(np.float32)
        thr = 3.0 * max(la.line_width, lb.line_width) + 3.0
        m, inliers = cv2.estimateAffinePartial2D(
            src, dst, method=cv2.RANSAC, ransacReprojThreshold=thr, maxIters=4000, confidence=0.999, refineIters=10
        )
        if m is not None and inliers is not None and int(inliers.sum()) >= max(6, 0.2 * len(src)):
            s = float(np.hypot(m[0, 0], m[1, 0]))
            if 0.5 < s < 2.0:
                # convert x' = A x + t (xy) into row-col: swap both axes
                return np.array([[m[1, 1], m[1, 0], m[1, 2]], [m[0, 1], m[0, 0], m[0, 2]]], np.float64)
    ca, sa = _foreground(la)
    cb, sb = _foreground(lb)
    s = sb / sa if sa > 0 else 1.0
    t = cb - s * ca
    return np.array([[s, 0.0, t[0]], [0.0, s, t[1]]], np.float64)


def _foreground(lab: Labeling) -> tuple[np.ndarray, float]:
    fg = lab.filled != lab.background
    if not fg.any():
        h, w = lab.labels.shape
        return np.array([h / 2, w / 2]), float(np.sqrt(h * w))
    r, c = np.nonzero(fg)
    return np.array([r.mean(), c.mean()]), float(np.sqrt(fg.sum()))


def _apply(m: np.ndarray, pts: np.ndarray) -> np.ndarray:
    return pts @ m[:, :2].T + m[:, 2]


def motion_features(
    la: Labeling,
    lb: Labeling,
    *,
    matches: np.ndarray,
    point_pairs: np.ndarray,
    params: MotionParams = MotionParams(),
) -> MotionFeatures:
    """Precompute the ``motion`` matcher's features of a pair of frames.

    ``matches`` is the (n_a, n_b) AKAZE match count, ``point_pairs`` the (M, 4) matched
    keypoints (row_a, col_a, row_b, col_b).
    """
    motion = _global_motion(la, lb, point_pairs)
    scale_factor = float(np.sqrt(abs(np.linalg.det(motion[:, :2]))))
    # overlap of warped A labels with B labels
    hb, wb = lb.labels.shape
    m_xy = np.array([[motion[1, 1], motion[1, 0], motion[1, 2]], [motion[0, 1], motion[0, 0], motion[0, 2]]])
    warped = cv2.warpAffine(
        la.labels.astype(np.float32), m_xy, (wb, hb), flags=cv2.INTER_NEAREST, borderValue=0
    ).astype(np.int64)
    key = warped.ravel() * (lb.n + 1) + lb.labels.ravel()
    inter = np.bincount(key, minlength=(la.n + 1) * (lb.n + 1)).reshape(la.n + 1, lb.n + 1)[1:, 1:].astype(np.float64)
    area_a = la.areas.astype(np.float64) * scale_factor**2
    area_b = lb.areas.astype(np.float64)
    overlap_b = inter / np.maximum(area_b[None, :], 1)
    size = np.log(area_a[:, None] / area_b[None, :])
    sh_a, sh_b = _shape(la), _shape(lb)
    shape = np.sqrt(((sh_a[:, None, :] - sh_b[None, :, :]) ** 2).sum(-1))
    col_a = np.array([r.color for r in la.regions]).reshape(-1, 3)
    col_b = np.array([r.color for r in lb.regions]).reshape(-1, 3)
    colour = np.sqrt(((col_a[:, None, :] - col_b[None, :, :]) ** 2).sum(-1)) / 255.0 / np.sqrt(3)
    unary = (
        0.5 * (size / params.sigma_size) ** 2
        + 0.5 * (shape / params.sigma_shape) ** 2
        + 0.5 * (colour / params.sigma_colour) ** 2
        - params.feature_weight * np.log1p(matches)
    )
    bg_a, bg_b = la.background, lb.background
    unary[bg_a - 1, :] = _BIG
    unary[:, bg_b - 1] = _BIG
    unary[bg_a - 1, bg_b - 1] = -_BIG / 1e3  # the backgrounds correspond
    _, size_b = _foreground(lb)
    # a grid sample of about 250,000 pixels of A's areas, for the overlap after motion
    step = int(np.clip(np.sqrt(la.labels.size / 250_000), 1, 4))
    sub = la.labels[::step, ::step]
    rr, cc = np.nonzero(sub > 0)
    pix = np.stack([rr * step, cc * step], axis=1).astype(np.float64)
    ids = sub[rr, cc].astype(np.int64)
    flow = _flow(warped, lb.labels)
    base = _apply(motion, pix)
    bi = np.clip(np.rint(base).astype(np.int64), 0, [hb - 1, wb - 1])
    moved = base + flow[bi[:, 0], bi[:, 1]]
    cnt = np.maximum(np.bincount(ids, minlength=la.n + 1)[1:], 1)
    flow_centroids = np.stack(
        [np.bincount(ids, weights=moved[:, k], minlength=la.n + 1)[1:] / cnt for k in range(2)], axis=1
    )
    empty = np.bincount(ids, minlength=la.n + 1)[1:] == 0
    flow_centroids[empty] = _apply(motion, la.centroids)[empty]
    agreement = _contour_agreement(la, lb, m_xy, flow, width=max(la.line_width, lb.line_width))
    unary = unary - params.contour_weight * agreement
    unary[bg_a - 1, bg_b - 1] = -_BIG / 1e3
    return MotionFeatures(
        motion=motion,
        unary=unary,
        centroids_a=la.centroids,
        centroids_b=lb.centroids,
        radius_a=np.sqrt(la.areas.astype(np.float64)) * scale_factor,
        radius_b=np.sqrt(lb.areas.astype(np.float64)),
        overlap_b=overlap_b,
        contour=agreement,
        neighbours_a=_neighbours(la),
        boundary_share_a=_adjacency_matrix(la, normalise=True),
        adjacent_b=_adjacency_matrix(lb, normalise=False),
        scale=0.02 * size_b,
        background_a=bg_a,
        background_b=bg_b,
        pixels_a=pix,
        pixel_ids_a=ids,
        pixel_flow_a=moved,
        flow_centroids_a=flow_centroids,
        labels_b=lb.labels,
        pixel_weight=float(step * step),
    )


def _boundary(lab: np.ndarray) -> np.ndarray:
    """Pixels with a 4-neighbour of another label."""
    b = np.zeros(lab.shape, bool)
    dv = lab[1:, :] != lab[:-1, :]
    dh = lab[:, 1:] != lab[:, :-1]
    b[1:, :] |= dv
    b[:-1, :] |= dv
    b[:, 1:] |= dh
    b[:, :-1] |= dh
    return b


def _contour_agreement(
    la: Labeling, lb: Labeling, m_xy: np.ndarray, flow: np.ndarray, *, width: float
) -> np.ndarray:
    """(n_a, n_b) how well the outlines of two areas coincide after the motion.

    A's filled label map is moved into B by the global motion and the optical flow; a
    boundary pixel of area j of B is explained by area i when it lies in i after the move
    and within ``1.5 * width + 1`` px of a moved boundary, and vice versa. The score is the
    mean of the two explained shares. The pieces of an area split by an occluder share
    most of their outline with it; the occluder shares almost none.
    """
    hb, wb = lb.filled.shape
    moved = cv2.warpAffine(la.filled.astype(np.float32), m_xy, (wb, hb), flags=cv2.INTER_NEAREST, borderValue=0)
    grid_c, grid_r = np.meshgrid(np.arange(wb, dtype=np.float32), np.arange(hb, dtype=np.float32))
    back_c = grid_c - flow[:, :, 1]
    back_r = grid_r - flow[:, :, 0]
    moved = cv2.remap(moved, back_c, back_r, interpolation=cv2.INTER_NEAREST, borderValue=0).astype(np.int64)
    fb = lb.filled.astype(np.int64)
    edge_a = _boundary(moved) & (moved > 0)
    edge_b = _boundary(fb)
    tol = 1.5 * width + 1.0
    near_a = cv2.distanceTransform((~edge_a).astype(np.uint8), cv2.DIST_L2, 3) <= tol
    near_b = cv2.distanceTransform((~edge_b).astype(np.uint8), cv2.DIST_L2, 3) <= tol
    n_a, n_b = la.n, lb.n
    size = (n_a + 1) * (n_b + 1)
    key = moved * (n_b + 1) + fb
    on_b = np.bincount(key[edge_b & near_a], minlength=size).reshape(n_a + 1, n_b + 1)
    on_a = np.bincount(key[edge_a & near_b], minlength=size).reshape(n_a + 1, n_b + 1)
    len_b = np.bincount(fb[edge_b], minlength=n_b + 1).astype(np.float64)
    len_a = np.bincount(moved[edge_a], minlength=n_a + 1).astype(np.float64)
    share_b = on_b / np.maximum(len_b[None, :], 1)
    share_a = on_a / np.maximum(len_a[:, None], 1)
    return (0.5 * (share_a + share_b))[1:, 1:]


def _flow(labels_a_in_b: np.ndarray, labels_b: np.ndarray) -> np.ndarray:
    """Dense optical flow (row, col) from A, already warped into B's frame, to B.

    OpenCV's DIS flow on the two line drawings, slightly blurred so the thin lines give
    gradients. Returns (H_b, W_b, 2) float32 displacements in (row, col) order.
    """
    def prep(lab: np.ndarray) -> np.ndarray:
        img = np.where(lab > 0, 255, 0).astype(np.uint8)
        return cv2.GaussianBlur(img, (0, 0), 2.0)

    h, w = labels_b.shape
    scale = min(1.0, FLOW_SIDE / max(h, w))
    a, b = prep(labels_a_in_b), prep(labels_b)
    if scale < 1.0:
        size = (round(w * scale), round(h * scale))
        a = cv2.resize(a, size, interpolation=cv2.INTER_AREA)
        b = cv2.resize(b, size, interpolation=cv2.INTER_AREA)
    dis = cv2.DISOpticalFlow_create(cv2.DISOPTICAL_FLOW_PRESET_MEDIUM)
    f = dis.calc(a, b, None)  # (dx, dy) at the cv edge
    if scale < 1.0:
        f = cv2.resize(f, (w, h), interpolation=cv2.INTER_LINEAR) / scale
    return np.ascontiguousarray(f[:, :, ::-1])


def _overlap_iou(mf: MotionFeatures, shift: np.ndarray) -> np.ndarray:
    """(n_a, n_b) IoU of each area of A, moved by the global motion, the optical flow
    and its own extra ``shift``, with each area of B."""
    tgt = mf.pixel_flow_a + shift[mf.pixel_ids_a - 1]
    r = np.rint(tgt[:, 0]).astype(np.int64)
    c = np.rint(tgt[:, 1]).astype(np.int64)
    hb, wb = mf.labels_b.shape
    ok = (r >= 0) & (r < hb) & (c >= 0) & (c < wb)
    n_a, n_b = len(mf.centroids_a), len(mf.centroids_b)
    key = mf.pixel_ids_a[ok] * (n_b + 1) + mf.labels_b[r[ok], c[ok]]
    inter = np.bincount(key, minlength=(n_a + 1) * (n_b + 1)).reshape(n_a + 1, n_b + 1)[1:, 1:]
    inter = inter * mf.pixel_weight
    area_a = mf.radius_a**2
    area_b = mf.radius_b**2
    return inter / np.maximum(area_a[:, None] + area_b[None, :] - inter, 1.0)


def _position_cost(mf: MotionFeatures, predicted: np.ndarray, params: MotionParams) -> np.ndarray:
    d = np.sqrt(((predicted[:, None, :] - mf.centroids_b[None, :, :]) ** 2).sum(-1))
    unit = 0.5 * (mf.radius_a[:, None] + mf.radius_b[None, :]) + mf.scale
    return 0.5 * (d / (unit * params.sigma_position)) ** 2


def _assign(cost: np.ndarray, no_match: float) -> list[tuple[int, int]]:
    """One-to-one assignment with a "no match" option of cost ``no_match`` per area."""
    n_a, n_b = cost.shape
    big = np.full((n_a + n_b, n_b + n_a), _BIG)
    big[:n_a, :n_b] = np.minimum(cost, _BIG)
    big[:n_a, n_b:] = np.where(np.eye(n_a, dtype=bool), no_match, _BIG)
    big[n_a:, :n_b] = np.where(np.eye(n_b, dtype=bool), no_match, _BIG)
    big[n_a:, n_b:] = 0.0
    rows, cols = linear_sum_assignment(big)
    return [(int(r), int(c)) for r, c in zip(rows, cols) if r < n_a and c < n_b and big[r, c] < no_match * 2 and big[r, c] < _BIG / 2]


def _neighbour_shift(mf: MotionFeatures, pairs: list[tuple[int, int]]) -> np.ndarray:
    """Correction to each area's flow-predicted position: the median of how far its
    matched neighbours landed from their own prediction (half of it for a lone one)."""
    resid = np.full(mf.flow_centroids_a.shape, np.nan)
    for i, j in pairs:
        resid[i] = mf.centroids_b[j] - mf.flow_centroids_a[i]
    out = np.zeros(resid.shape)
    for i, (ids, wts) in enumerate(mf.neighbours_a):
        if len(ids) == 0:
            continue
        r = resid[ids - 1]
        ok = ~np.isnan(r[:, 0]) & (ids != mf.background_a)
        if ok.sum() >= 2:
            out[i] = np.median(r[ok], axis=0)
        elif ok.any():
            out[i] = r[ok][0] * 0.5
    return out


def motion_match(
    la: Labeling,
    lb: Labeling,
    mf: MotionFeatures,
    *,
    constraints: Constraints = Constraints(),
    params: MotionParams = MotionParams(),
) -> Matching:
    """Match areas with the ``motion`` matcher.

    Parameters
    ----------
    la, lb : Labeling
    mf : MotionFeatures
        From :func:`motion_features` (compute once, reuse when re-solving).
    constraints : Constraints
    params : MotionParams

    Returns
    -------
    Matching
        Scores are confidences in [0, 1]: ``1 - exp(-margin / 2)``, where the margin is
        how much cheaper the pair is than the best alternative for either of its areas
        (another partner, or no match); 1 for a pair the user forced. An area that appears
        in two pairs is a many-to-one match.
    """
    constraints.validate(la.n, lb.n)
    n_a, n_b = la.n, lb.n
    blocked = np.zeros((n_a, n_b), bool)
    for a, b in constraints.forbidden:
        blocked[a - 1, b - 1] = True
    free_a = np.ones(n_a, bool)
    free_b = np.ones(n_b, bool)
    for a in constraints.unmatched_a:
        free_a[a - 1] = False
    for b in constraints.unmatched_b:
        free_b[b - 1] = False
    forced = [(a - 1, b - 1) for a, b in constraints.forced]
    for i, j in forced:
        free_a[i] = free_b[j] = False
    ia, jb = np.flatnonzero(free_a), np.flatnonzero(free_b)
    pairs: list[tuple[int, int]] = list(forced)
    cost = mf.unary
    for it in range(params.iterations + 1):
        # round 0 knows only the user's pairs; later rounds all pairs of the round before
        shift = _neighbour_shift(mf, pairs) if pairs else np.zeros(mf.flow_centroids_a.shape)
        cost = (
            mf.unary
            + _position_cost(mf, mf.flow_centroids_a + shift, params)
            - params.overlap_weight * _overlap_iou(mf, shift)
            - params.context_weight * _context(mf, pairs, n_b)
        )
        cost = np.where(blocked, _BIG, cost)
        sub = cost[np.ix_(ia, jb)]
        found = _assign(sub, params.no_match_cost) if len(ia) and len(jb) else []
        new = forced + [(int(ia[r]), int(jb[c])) for r, c in found]
        if it > 0 and sorted(new) == sorted(pairs):
            break
        pairs = new
    pairs = pairs + _many_to_one(mf, pairs, cost, free_a, free_b, blocked, params)
    user = [k < len(forced) for k in range(len(pairs))]
    scores = [1.0 if u else _confidence(cost, i, j, params.no_match_cost) for (i, j), u in zip(pairs, user)]
    order = sorted(range(len(pairs)), key=lambda k: pairs[k])
    return Matching(
        pairs=np.array([[pairs[k][0] + 1, pairs[k][1] + 1] for k in order], np.int64).reshape(-1, 2),
        scores=np.array([scores[k] for k in order], np.float64),
        user=np.array([user[k] for k in order], bool),
        n_a=n_a,
        n_b=n_b,
        method="motion",
    )


def _confidence(cost: np.ndarray, i: int, j: int, no_match: float) -> float:
    """``1 - exp(-margin / 2)``: how much cheaper the pair is than the best alternative
    for either of its areas (another partner, or no match)."""
    row = np.delete(cost[i], j)
    col = np.delete(cost[:, j], i)
    alt = min(no_match, row.min() if len(row) else np.inf, col.min() if len(col) else np.inf)
    return float(1.0 - np.exp(-max(alt - cost[i, j], 0.0) / 2.0))


def _many_to_one(
    mf: MotionFeatures,
    pairs: list[tuple[int, int]],
    cost: np.ndarray,
    free_a: np.ndarray,
    free_b: np.ndarray,
    blocked: np.ndarray,
    params: MotionParams,
) -> list[tuple[int, int]]:
    """Pair each area left without a partner with its cheapest candidate, when that costs
    less than leaving it unmatched and the evidence says it is a piece of the same area:
    their outlines agree (a quarter or more, see ``_contour_agreement``), and it lies
    beside the candidate's partner (an area cut in two by a line in one frame only), or
    the candidate, moved by the global motion, covers at least half of it (an area split
    in two by an occluder)."""
    matched_a = {i for i, _ in pairs}
    matched_b = {j for _, j in pairs}
    partner_of_a = dict(pairs)
    partner_of_b = {j: i for i, j in pairs}
    adj_a = mf.boundary_share_a
    adj_b = mf.adjacent_b
    c = np.where(blocked, _BIG, cost)
    c[:, ~free_b] = _BIG
    c[~free_a, :] = _BIG
    extra = []
    for j in np.flatnonzero(free_b):
        if j in matched_b or j == mf.background_b - 1:
            continue
        i = int(np.argmin(c[:, j]))
        sibling = partner_of_a.get(i)
        beside = sibling is not None and adj_b[sibling, j] > 0
        if c[i, j] < params.no_match_cost and i != mf.background_a - 1 and mf.contour[i, j] >= 0.25 and (beside or mf.overlap_b[i, j] >= 0.5):
            extra.append((i, int(j)))
    for i in np.flatnonzero(free_a):
        if i in matched_a or i == mf.background_a - 1:
            continue
        j = int(np.argmin(c[i, :]))
        sibling = partner_of_b.get(j)
        beside = sibling is not None and adj_a[sibling, i] > 0
        if c[i, j] < params.no_match_cost and j != mf.background_b - 1 and mf.contour[i, j] >= 0.25 and beside:
            extra.append((int(i), j))
    return extra
