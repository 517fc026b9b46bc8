"""Tiny hand-made line drawings with known answers, shared by the core tests."""

from __future__ import annotations

import cv2
import numpy as np


def blank(h: int = 120, w: int = 160) -> np.ndarray:
    return np.full((h, w, 3), 255, np.uint8)


def figure(dr: int = 0, dc: int = 0, *, thickness: int = 2, h: int = 160, w: int = 200) -> np.ndarray:
    """A 'face': head outline (circle), two eyes (circles) and a mouth box, plus a body
    rectangle below. Shifted by (dr, dc). Areas: background, head, eye L, eye R, mouth,
    body = 6 closed areas."""
    im = blank(h, w)
    c = (100 + dc, 60 + dr)  # (x, y) at the cv edge
    cv2.circle(im, c, 35, (0, 0, 0), thickness)
    cv2.circle(im, (c[0] - 13, c[1] - 8), 7, (0, 0, 0), thickness)
    cv2.circle(im, (c[0] + 13, c[1] - 8), 7, (0, 0, 0), thickness)
    cv2.rectangle(im, (c[0] - 12, c[1] + 10), (c[0] + 12, c[1] + 20), (0, 0, 0), thickness)
    cv2.rectangle(im, (c[0] - 30, c[1] + 40), (c[0] + 30, c[1] + 90), (0, 0, 0), thickness)
    return im


#: (row, col) probe points, before shifting, inside each named area of :func:`figure`.
FIGURE_PROBES = {
    "background": (5, 5),
    "head": (60, 100 - 25),
    "eye_l": (52, 87),
    "eye_r": (52, 113),
    "mouth": (75, 100),
    "body": (130, 100),
}


def probe_ids(labeling, dr: int = 0, dc: int = 0) -> dict[str, int]:
    """Area id under each probe of :data:`FIGURE_PROBES` after a shift."""
    return {k: int(labeling.labels[r + dr, c + dc]) for k, (r, c) in FIGURE_PROBES.items()}
