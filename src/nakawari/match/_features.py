"""Per-pair features of the paper's matcher: AKAZE match counts N and area ratios S.

AKAZE runs once per frame; each keypoint is given to every area that its neighbourhood
(a circle of a quarter of the keypoint's diameter, at least 3 px) touches in the filled
label map. Descriptors are matched once between the frames (Hamming distance, Lowe's ratio
test at 0.8), and ``N[i, j]`` counts the good matches between a keypoint of area ``i`` and
one of area ``j``.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from scipy import sparse

from .. import _cv
from ..label import Labeling
from ._global import MotionFeatures, motion_features

__all__ = ["FEATURE_SIDE", "FrameFeatures", "PairFeatures", "frame_features", "pair_features"]


@dataclass(frozen=True)
class FrameFeatures:
    """AKAZE keypoints of one frame and the areas each one touches.

    ``owners`` is a (P, 2) array of (keypoint index, area id) rows.
    """

    points: np.ndarray
    sizes: np.ndarray
    descriptors: np.ndarray
    owners: np.ndarray


@dataclass(frozen=True)
class PairFeatures:
    """Similarity features of every (area of A, area of B) pair.

    Attributes
    ----------
    matches : (n_a, n_b) float64
        Number of good AKAZE matches between the two areas (the paper's N, before the +1).
    ratio : (n_a, n_b) float64
        Area ratio min/max in (0, 1] (the paper's S).
    point_pairs : (M, 4) float64
        The good keypoint matches as (row_a, col_a, row_b, col_b), for motion estimates.
    motion : MotionFeatures
        The precomputed cost terms of the ``motion`` matcher.
    """

    matches: np.ndarray
    ratio: np.ndarray
    point_pairs: np.ndarray
    motion: MotionFeatures


#: AKAZE runs on a copy scaled to at most this many pixels on the long side: the features
#: of line art are its corners and junctions, which survive the scaling, and detection
#: and matching time grow with the pixel count.
FEATURE_SIDE = 1280


def frame_features(gray: np.ndarray, labeling: Labeling) -> FrameFeatures:
    """Detect AKAZE once on a grey frame and give each keypoint to the areas it touches.

    A keypoint touches the areas found at its centre and at 8 points on a circle of a
    quarter of its diameter (at least 3 px) in the filled label map.
    """
    h, w = labeling.filled.shape
    scale = min(1.0, FEATURE_SIDE / max(h, w))
    small = gray if scale == 1.0 else cv2.resize(gray, (round(w * scale), round(h * scale)), interpolation=cv2.INTER_AREA)
    points, sizes, desc = _cv.akaze_detect(small)
    points, sizes = points / scale, sizes / scale
    if len(points) == 0:
        owners = np.zeros((0, 2), np.int64)
    else:
        rad = np.maximum(3.0, sizes / 4.0)
        ang = np.linspace(0, 2 * np.pi, 8, endpoint=False)
        dr = np.concatenate([[0.0], np.sin(ang)])
        dc = np.concatenate([[0.0], np.cos(ang)])
        rr = np.clip(np.rint(points[:, :1] + rad[:, None] * dr), 0, h - 1).astype(np.int64)
        cc = np.clip(np.rint(points[:, 1:] + rad[:, None] * dc), 0, w - 1).astype(np.int64)
        areas = labeling.filled[rr, cc]
        k = np.repeat(np.arange(len(points)), areas.shape[1])
        owners = np.unique(np.stack([k, areas.ravel()], axis=1), axis=0)
    return FrameFeatures(points=points, sizes=sizes, descriptors=desc, owners=owners.astype(np.int64))


def pair_features(
    fa: FrameFeatures, la: Labeling, fb: FrameFeatures, lb: Labeling, *, ratio_test: float = 0.8
) -> PairFeatures:
    """Match the keypoints of two frames once and count matches per area pair."""
    n_a, n_b = la.n, lb.n
    counts = np.zeros((n_a, n_b), dtype=np.float64)
    pairs = np.zeros((0, 4))
    if len(fa.descriptors) >= 2 and len(fb.descriptors) >= 2:
        matcher = cv2.BFMatcher(cv2.NORM_HAMMING)
        knn = matcher.knnMatch(fa.descriptors, fb.descriptors, k=2)
        good = [(m[0].queryIdx, m[0].trainIdx) for m in knn if len(m) == 2 and m[0].distance < ratio_test * m[1].distance]
        if good:
            g = np.array(good, dtype=np.int64)
            pairs = np.concatenate([fa.points[g[:, 0]], fb.points[g[:, 1]]], axis=1)
            # (match, area of A) x (match, area of B) on the shared match index
            ka = sparse.csr_matrix((np.ones(len(fa.owners)), (fa.owners[:, 0], fa.owners[:, 1])), shape=(len(fa.points), n_a + 1))
            kb = sparse.csr_matrix((np.ones(len(fb.owners)), (fb.owners[:, 0], fb.owners[:, 1])), shape=(len(fb.points), n_b + 1))
            counts = np.asarray((ka[g[:, 0]].T @ kb[g[:, 1]]).todense())[1:, 1:].astype(np.float64)
    area_a = la.areas.astype(np.float64)[:, None]
    area_b = lb.areas.astype(np.float64)[None, :]
    ratio = np.minimum(area_a, area_b) / np.maximum(area_a, area_b)
    return PairFeatures(
        matches=counts,
        ratio=ratio,
        point_pairs=pairs,
        motion=motion_features(la, lb, matches=counts, point_pairs=pairs),
    )
