"""Per-pair features of the paper's matcher: AKAZE match counts N and area ratios S.

AKAZE runs once per frame; each keypoint is given to every area that its neighbourhood
(a disc of a quarter of the keypoint's diameter, at least 3 px) touches in the filled
label map. Descriptors are matched once between the frames (Hamming distance, Lowe's ratio
test at 0.8), and ``N[i, j]`` counts the good matches between a keypoint of area ``i`` and
one of area ``j``.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from .. import _cv
from ..label import Labeling
from ._global import MotionFeatures, motion_features

__all__ = ["FrameFeatures", "PairFeatures", "frame_features", "pair_features"]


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


def frame_features(gray: np.ndarray, labeling: Labeling) -> FrameFeatures:
    """Detect AKAZE once on a grey frame and give each keypoint to the areas it touches."""
    points, sizes, desc = _cv.akaze_detect(gray)
    h, w = labeling.filled.shape
    owners: list[tuple[int, int]] = []
    for k, ((r, c), s) in enumerate(zip(points.tolist(), sizes.tolist())):
        rad = max(3, int(round(s / 4)))
        r0, c0 = int(round(r)), int(round(c))
        win = labeling.filled[max(0, r0 - rad) : r0 + rad + 1, max(0, c0 - rad) : c0 + rad + 1]
        for area in np.unique(win).tolist():
            owners.append((k, area))
    return FrameFeatures(
        points=points,
        sizes=sizes,
        descriptors=desc,
        owners=np.array(owners, dtype=np.int64).reshape(-1, 2),
    )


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
            own_a = _owner_lists(fa.owners, len(fa.points))
            own_b = _owner_lists(fb.owners, len(fb.points))
            for qa, tb in g.tolist():
                for i in own_a[qa]:
                    for j in own_b[tb]:
                        counts[i - 1, j - 1] += 1.0
    area_a = la.areas.astype(np.float64)[:, None]
    area_b = lb.areas.astype(np.float64)[None, :]
    ratio = np.minimum(area_a, area_b) / np.maximum(area_a, area_b)
    return PairFeatures(
        matches=counts,
        ratio=ratio,
        point_pairs=pairs,
        motion=motion_features(la, lb, matches=counts, point_pairs=pairs),
    )


def _owner_lists(owners: np.ndarray, n: int) -> list[list[int]]:
    out: list[list[int]] = [[] for _ in range(n)]
    for k, area in owners.tolist():
        out[k].append(area)
    return out
