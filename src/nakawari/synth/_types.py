"""The :class:`SynthCase` record and argument validation shared by ``synth`` modules."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = [
    "DEGRADATIONS",
    "KINDS",
    "SynthCase",
    "check_degradations",
    "check_kind",
    "check_seed",
    "check_size",
    "frozen",
]

#: The four kinds of cut of the paper: little/large movement, without/with a change of
#: front/back order.
KINDS: tuple[str, ...] = ("ca", "cb", "cc", "cd")
#: Named degradations, in the order in which they are applied and recorded.
DEGRADATIONS: tuple[str, ...] = ("shade", "crop", "width", "gaps", "scan", "jpeg")

_MIN_SIDE = 64
_MAX_SIDE = 8192


@dataclass(frozen=True, eq=False)
class SynthCase:
    """A synthetic keyframe pair with exact ground truth.

    All arrays are read-only. Coordinates are ``(row, col)``.

    Attributes
    ----------
    a, b : numpy.ndarray
        ``(H, W, 3)`` uint8 RGB keyframes A and B (black lines on white).
    middle : numpy.ndarray
        ``(H, W, 3)`` uint8 RGB true middle frame at t = 0.5 (see ``generate_case``).
    parts_a, parts_b, parts_middle : numpy.ndarray
        ``(H, W)`` int32 part id per pixel; 0 on line pixels (clean intensity < 128).
    part_names : tuple of str
        Name of each part id; ``part_names[0] == "line"``, ``part_names[1] == "background"``.
    stroke_truth : tuple of (int, int)
        Sorted pairs ``(p, q)``, ``p < q``, adjacent (``stroke_pairs`` with
        ``max_gap=stroke_gap``) in both A and B: the stroke between p and q in A
        corresponds to the stroke between p and q in B.
    transforms_ab : dict of int to numpy.ndarray
        Part id -> 2x3 float64 matrix taking ``(row, col, 1)`` in A to ``(row, col)`` in B
        (exact for the rigid parts of the character, camera included; for "many" the
        sheet's similarity, translated to follow the warp at each cell's seed).
    depth_order_a, depth_order_b : tuple of int
        Part ids back to front as painted in A and in B.
    kind : str
        One of :data:`KINDS`, or ``"many"``.
    seed : int
    degradations : tuple of str
        Applied degradations, in :data:`DEGRADATIONS` order.
    size : (int, int)
        ``(height, width)``.
    line_width : float
        Nominal line width in px.
    stroke_gap : float
        ``max_gap`` used for ``stroke_truth`` (largest line width + 2 px).
    """

    a: np.ndarray
    b: np.ndarray
    middle: np.ndarray
    parts_a: np.ndarray
    parts_b: np.ndarray
    parts_middle: np.ndarray
    part_names: tuple[str, ...]
    stroke_truth: tuple[tuple[int, int], ...]
    transforms_ab: dict[int, np.ndarray] = field(repr=False)
    depth_order_a: tuple[int, ...] = field(repr=False)
    depth_order_b: tuple[int, ...] = field(repr=False)
    kind: str = "ca"
    seed: int = 0
    degradations: tuple[str, ...] = ()
    size: tuple[int, int] = (720, 960)
    line_width: float = 3.0
    stroke_gap: float = 5.0

    def __repr__(self) -> str:
        return (
            f"SynthCase(kind={self.kind!r}, seed={self.seed}, size={self.size}, "
            f"degradations={self.degradations}, parts={len(self.part_names) - 1}, "
            f"stroke_truth={len(self.stroke_truth)} pairs)"
        )


def frozen(a: np.ndarray) -> np.ndarray:
    """``a`` as a contiguous read-only array."""
    out = np.ascontiguousarray(a)
    out.setflags(write=False)
    return out


def check_kind(kind: object, allowed: tuple[str, ...] = KINDS) -> str:
    if not isinstance(kind, str) or kind not in allowed:
        raise ValueError(f"kind: expected one of {', '.join(allowed)}, got {kind!r}")
    return kind


def check_seed(seed: object) -> int:
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or int(seed) < 0:
        raise ValueError(f"seed: expected a non-negative int, got {seed!r}")
    return int(seed)


def check_size(size: object) -> tuple[int, int]:
    ok = (
        isinstance(size, (tuple, list))
        and len(size) == 2
        and all(isinstance(s, (int, np.integer)) and not isinstance(s, bool) for s in size)
    )
    if ok:
        h, w = int(size[0]), int(size[1])  # type: ignore[index]
        if _MIN_SIDE <= h <= _MAX_SIDE and _MIN_SIDE <= w <= _MAX_SIDE:
            return h, w
    raise ValueError(
        f"size: expected (height, width) ints in [{_MIN_SIDE}, {_MAX_SIDE}], got {size!r}"
    )


def check_degradations(degradations: object) -> tuple[str, ...]:
    if isinstance(degradations, str) or not isinstance(degradations, (tuple, list)):
        raise ValueError(f"degradations: expected a tuple of names, got {degradations!r}")
    for d in degradations:
        if d not in DEGRADATIONS:
            raise ValueError(
                f"degradations: expected names from {', '.join(DEGRADATIONS)}, got {d!r}"
            )
    if len(set(degradations)) != len(degradations):
        raise ValueError(f"degradations: expected distinct names, got {tuple(degradations)!r}")
    return tuple(d for d in DEGRADATIONS if d in degradations)
