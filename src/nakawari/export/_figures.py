"""Pictures of a correspondence: matched areas / strokes of A and B in the same colour."""

from __future__ import annotations

import colorsys

import cv2
import numpy as np

from ..label import Labeling
from ..match import Matching
from ..strokes import Stroke, StrokeMatching

__all__ = ["areas_figure", "pair_colours", "strokes_figure"]

_GAP = 16


def pair_colours(n: int) -> np.ndarray:
    """``n`` distinct, deterministic RGB colours (golden-ratio hue steps), (n, 3) uint8."""
    out = np.zeros((n, 3), np.uint8)
    for k in range(n):
        h = (k * 0.618033988749895) % 1.0
        s = 0.55 + 0.35 * ((k * 7) % 3) / 2
        v = 0.95 - 0.2 * ((k * 5) % 2)
        out[k] = np.round(np.array(colorsys.hsv_to_rgb(h, s, v)) * 255)
    return out


def _side_by_side(left: np.ndarray, right: np.ndarray) -> np.ndarray:
    h = max(left.shape[0], right.shape[0])
    out = np.full((h, left.shape[1] + _GAP + right.shape[1], 3), 255, np.uint8)
    out[: left.shape[0], : left.shape[1]] = left
    out[: right.shape[0], left.shape[1] + _GAP :] = right
    return out


def _hatch(shape: tuple[int, int]) -> np.ndarray:
    r, c = np.indices(shape)
    return ((r + c) % 8) < 2


def areas_figure(la: Labeling, lb: Labeling, matching: Matching) -> np.ndarray:
    """A and B side by side; matched areas share a colour, unmatched ones are hatched grey.

    The background is left white when matched (it would otherwise dominate the picture).
    """
    colours = pair_colours(len(matching.pairs))
    images = []
    for side, lab in ((0, la), (1, lb)):
        lut = np.full((lab.n + 1, 3), 200, np.uint8)
        matched = np.zeros(lab.n + 1, bool)
        for k, pair in enumerate(matching.pairs.tolist()):
            lut[pair[side]] = colours[k]
            matched[pair[side]] = True
        if matched[lab.background]:
            lut[lab.background] = 255
        lut[0] = 0
        img = lut[lab.labels]
        hatch = _hatch(lab.labels.shape) & ~matched[lab.labels] & (lab.labels > 0)
        img[hatch] = (120, 120, 120)
        images.append(img)
    return _side_by_side(images[0], images[1])


def _draw(canvas: np.ndarray, stroke: Stroke, colour: tuple[int, int, int], thickness: int) -> None:
    pts = np.round(stroke.points[:, ::-1]).astype(np.int32).reshape(-1, 1, 2)  # (x, y) for cv2
    cv2.polylines(canvas, [pts], False, colour, thickness, lineType=cv2.LINE_AA)


def strokes_figure(
    shape_a: tuple[int, int],
    strokes_a: tuple[Stroke, ...],
    shape_b: tuple[int, int],
    strokes_b: tuple[Stroke, ...],
    matching: StrokeMatching,
) -> np.ndarray:
    """A's and B's strokes side by side; matched strokes share a colour, others light grey."""
    colours = pair_colours(len(matching.pairs))
    out = []
    for side, shape, strokes in ((0, shape_a, strokes_a), (1, shape_b, strokes_b)):
        canvas = np.full((*shape, 3), 255, np.uint8)
        colour_of = {int(p[side]): tuple(int(v) for v in colours[k]) for k, p in enumerate(matching.pairs)}
        for s in strokes:
            if s.id not in colour_of:
                _draw(canvas, s, (190, 190, 190), 1)
        for s in strokes:
            if s.id in colour_of:
                _draw(canvas, s, colour_of[s.id], 2)
        out.append(canvas)
    return _side_by_side(out[0], out[1])
