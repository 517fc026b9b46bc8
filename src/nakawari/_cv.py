"""The OpenCV edge: version bridges and the only place where (x, y) order appears.

Everything outside this module speaks (row, col). Functions here take and return
(row, col) arrays and convert to OpenCV's (x, y) internally.
"""

from __future__ import annotations

import cv2
import numpy as np

__all__ = ["akaze_detect", "crossing_number", "distance_to_zero", "nearest_core", "nearest_label", "skeleton"]


def _akaze_factory():  # pragma: no cover - depends on the installed OpenCV
    # OpenCV 4.x exposes AKAZE in the main module; 5.x moved it to xfeatures2d (contrib).
    if hasattr(cv2, "AKAZE_create"):
        return cv2.AKAZE_create
    xf = getattr(cv2, "xfeatures2d", None)
    if xf is not None and hasattr(xf, "AKAZE_create"):
        return xf.AKAZE_create
    raise ImportError(
        "OpenCV has no AKAZE: install opencv-contrib-python-headless (4.x or 5.x), "
        f"found cv2 {cv2.__version__}"
    )


def akaze_detect(gray: np.ndarray, *, threshold: float = 0.001) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Detect AKAZE keypoints once on a grey uint8 image.

    Returns
    -------
    points : (K, 2) float64, (row, col)
    sizes : (K,) float64, keypoint diameter in px
    descriptors : (K, 61) uint8 binary MLDB descriptors (empty (0, 61) if none)
    """
    detector = _akaze_factory()(threshold=threshold)
    kps, desc = detector.detectAndCompute(gray, None)
    if not kps or desc is None:
        return np.zeros((0, 2)), np.zeros(0), np.zeros((0, 61), np.uint8)
    xy = np.array([kp.pt for kp in kps], dtype=np.float64)
    sizes = np.array([kp.size for kp in kps], dtype=np.float64)
    return xy[:, ::-1].copy(), sizes, desc


def skeleton(mask: np.ndarray) -> np.ndarray:
    """One-pixel-wide skeleton (Zhang-Suen thinning) of a boolean mask, as bool."""
    return cv2.ximgproc.thinning(mask.astype(np.uint8) * 255) > 0


def crossing_number(sk: np.ndarray) -> np.ndarray:
    """Number of runs of skeleton pixels in the ring of 8 neighbours of each pixel (int8).

    1 marks a line end, 2 a pixel inside a line, 3 or more a junction.
    """
    p = np.pad(sk, 1).astype(np.int8)
    h, w = sk.shape
    ring = [(0, 0), (0, 1), (0, 2), (1, 2), (2, 2), (2, 1), (2, 0), (1, 0)]
    nbs = [p[dr : dr + h, dc : dc + w] for dr, dc in ring]
    return sum(((nbs[k] == 0) & (nbs[(k + 1) % 8] == 1)).astype(np.int8) for k in range(8))


def distance_to_zero(mask: np.ndarray) -> np.ndarray:
    """Euclidean distance of each True pixel to the nearest False pixel (float32)."""
    return cv2.distanceTransform(mask.astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE)


def nearest_label(labels: np.ndarray) -> np.ndarray:
    """Give every 0 pixel of an int label map the label of its nearest labelled pixel.

    Uses OpenCV's Voronoi distance transform, which numbers the zero pixels of its input
    in raster order; that order is mapped back to ``labels``.
    """
    holes = (labels == 0).astype(np.uint8)
    if not holes.any():
        return labels.copy()
    if holes.all():
        raise ValueError("labels: expected at least one labelled pixel, got none")
    _, vor = cv2.distanceTransformWithLabels(
        holes, cv2.DIST_L2, cv2.DIST_MASK_5, labelType=cv2.DIST_LABEL_PIXEL
    )
    seeds = labels[labels > 0]
    return seeds[vor - 1].astype(labels.dtype)


def nearest_core(core: np.ndarray, comp: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distance of every pixel to the nearest ``core`` pixel and that pixel's ``comp`` label."""
    dist, vor = cv2.distanceTransformWithLabels(
        (~core).astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_5, labelType=cv2.DIST_LABEL_PIXEL
    )
    return dist, comp[core][vor - 1]
