"""Shape primitives, 2x3 similarity transforms and polygon rasterisation for ``synth``.

All coordinates are ``(row, col)``. Shapes are built in a bone's local frame ``(u, v)``
(``u`` along the bone, ``v`` perpendicular to it) and mapped to the image by a 2x3
matrix ``M`` with ``M @ (u, v, 1) = (row, col)``.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

__all__ = [
    "apply",
    "arc",
    "band",
    "capsule",
    "compose",
    "ellipse",
    "fill_polygon",
    "frame_matrix",
    "invert",
    "rotation_about",
    "shade_mask",
]

_SHIFT = 4  # fixed-point bits for cv2.fillPoly: 1/16 px vertex precision
_ONE = 1 << _SHIFT


def frame_matrix(origin: np.ndarray, angle: float, scale: float) -> np.ndarray:
    """2x3 matrix of a bone frame at ``origin`` pointing along ``angle`` (radians).

    The bone axis ``u`` points along ``(cos angle, sin angle)`` in ``(row, col)``;
    ``v`` is ``u`` turned by +90 degrees.
    """
    c, s = math.cos(angle) * scale, math.sin(angle) * scale
    return np.array([[c, -s, origin[0]], [s, c, origin[1]]], dtype=np.float64)


def compose(outer: np.ndarray, inner: np.ndarray) -> np.ndarray:
    """``outer ∘ inner`` for two 2x3 affine matrices."""
    return np.hstack([outer[:, :2] @ inner[:, :2], outer[:, :2] @ inner[:, 2:] + outer[:, 2:]])


def invert(m: np.ndarray) -> np.ndarray:
    """Inverse of an invertible 2x3 affine matrix."""
    a = np.linalg.inv(m[:, :2])
    return np.hstack([a, -a @ m[:, 2:]])


def rotation_about(center: tuple[float, float], angle: float, scale: float) -> np.ndarray:
    """2x3 similarity rotating by ``angle`` and scaling by ``scale`` about ``center``."""
    c, s = math.cos(angle) * scale, math.sin(angle) * scale
    lin = np.array([[c, -s], [s, c]])
    ctr = np.asarray(center, dtype=np.float64).reshape(2, 1)
    return np.hstack([lin, ctr - lin @ ctr])


def apply(m: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """Map ``(N, 2)`` points by a 2x3 matrix."""
    return pts @ m[:, :2].T + m[:, 2]


def ellipse(cu: float, cv: float, ru: float, rv: float, *, n: int = 40) -> np.ndarray:
    """Closed ellipse outline as ``(n, 2)`` ``(u, v)`` vertices."""
    t = np.linspace(0.0, 2.0 * math.pi, n, endpoint=False)
    return np.stack([cu + ru * np.cos(t), cv + rv * np.sin(t)], axis=1)


def arc(cu: float, cv: float, ru: float, rv: float, t0: float, t1: float, n: int) -> np.ndarray:
    """Open elliptic arc from angle ``t0`` to ``t1`` (degrees; 0 = +u, 90 = +v)."""
    t = np.radians(np.linspace(t0, t1, n))
    return np.stack([cu + ru * np.cos(t), cv + rv * np.sin(t)], axis=1)


def capsule(u0: float, u1: float, r0: float, r1: float, *, n: int = 12) -> np.ndarray:
    """Tapered capsule along ``u`` from ``u0`` (radius ``r0``) to ``u1`` (radius ``r1``)."""
    end = arc(u1, 0.0, r1, r1, -90.0, 90.0, n)
    start = arc(u0, 0.0, r0, r0, 90.0, 270.0, n)
    return np.vstack([end, start])


def band(curve: np.ndarray, half_width: np.ndarray | float) -> np.ndarray:
    """Closed polygon of a stroke of ``half_width`` around an open ``(N, 2)`` curve."""
    d = np.gradient(curve, axis=0)
    d /= np.maximum(np.linalg.norm(d, axis=1, keepdims=True), 1e-12)
    nrm = np.stack([-d[:, 1], d[:, 0]], axis=1)
    hw = np.broadcast_to(np.asarray(half_width, dtype=np.float64), (len(curve),))[:, None]
    return np.vstack([curve + nrm * hw, (curve - nrm * hw)[::-1]])


def _cv_points(poly: np.ndarray, factor: int, origin: tuple[int, int]) -> np.ndarray:
    # Pixel centre convention: 1x coordinate p lands on supersampled f*p + (f-1)/2.
    rc = poly * factor + (factor - 1) / 2.0
    rc = rc - np.asarray(origin, dtype=np.float64)
    return np.rint(rc[:, ::-1] * _ONE).astype(np.int32).reshape(-1, 1, 2)


def fill_polygon(labels: np.ndarray, poly: np.ndarray, value: int, factor: int) -> None:
    """Paint ``value`` into ``labels`` inside ``poly`` (1x ``(row, col)`` px), in place."""
    cv2.fillPoly(labels, [_cv_points(poly, factor, (0, 0))], int(value), cv2.LINE_8, _SHIFT)


def shade_mask(
    shape: tuple[int, int], poly: np.ndarray, lit: np.ndarray, factor: int, *, inside: bool
) -> tuple[tuple[slice, slice], np.ndarray] | None:
    """Mask of ``poly`` minus (``inside=False``) or intersected with (``inside=True``) ``lit``.

    Returns the bounding-box slices and the boolean mask inside them, or ``None`` when
    ``poly`` is outside the image.
    """
    h, w = shape
    rc = poly * factor + (factor - 1) / 2.0
    r0 = max(int(math.floor(rc[:, 0].min())) - 1, 0)
    c0 = max(int(math.floor(rc[:, 1].min())) - 1, 0)
    r1 = min(int(math.ceil(rc[:, 0].max())) + 2, h)
    c1 = min(int(math.ceil(rc[:, 1].max())) + 2, w)
    if r1 <= r0 or c1 <= c0:
        return None
    a = np.zeros((r1 - r0, c1 - c0), dtype=np.uint8)
    b = np.zeros_like(a)
    cv2.fillPoly(a, [_cv_points(poly, factor, (r0, c0))], 1, cv2.LINE_8, _SHIFT)
    cv2.fillPoly(b, [_cv_points(lit, factor, (r0, c0))], 1, cv2.LINE_8, _SHIFT)
    m = (a & b) if inside else (a & (1 - b))
    return (slice(r0, r1), slice(c0, c1)), m.astype(bool)
