"""Synthetic keyframe pairs with exact ground truth, for tests and benchmarks.

A seeded, articulated character (head, hair tufts, eyes, torso, collar, belt, arms,
legs, ...) is posed twice and drawn as black anti-aliased line art on white. Because
every closed area is painted from a known part, the part-id maps, the stroke
correspondence between the two frames, the depth order and the per-part rigid motion
are known exactly.

Rendering
---------
Parts are polygons attached to the bones of a skeleton. They are painted back to front
(painter's algorithm) with their part id into a label map; the lines are the boundaries
between different ids (line width ``line_width``, anti-aliased from a distance
transform computed at 2x supersampling). The ``parts`` maps hold the label on every
pixel whose clean intensity ``rint(255 * (1 - ink))`` is at least 128 and 0 on line
pixels, so the connected components of non-line pixels are exactly the visible pieces
of the parts (4- or 8-connected alike; an area split by an occluder keeps its id in
every piece). Tiny fragments, closed areas under 10 px (4-connected), are filled with
black ink in the image and set to 0 in the parts map, so the image and the map agree.
The line/non-line decision is made on the clean ink, before ``"gaps"`` are cut and
before the ``"scan"`` and ``"jpeg"`` noise; the ``"shade"`` lines count as line.

Part names say the *image* side: ``"upper_arm_left"`` is the arm on the left of the
picture. Part ids are fixed: the 45 base parts always have the same ids (1 =
``"background"``), and ``"shade"`` appends its parts after them.

Kinds of cut
------------
``"ca"``
    Little movement: joints change by at most 2.5 degrees (1 for spine and neck), the
    root by at most 4 px, 1 degree and 1 % of scale.
``"cb"``
    Large movement: limbs change by 25-55 degrees, the head by 10-18, the root moves by
    9-18 % of the width and turns by 5-12 degrees, scale changes by up to 10 %.
``"cc"``
    As ``"ca"``, but one arm is bent across the torso and is drawn behind the body in
    one frame and in front of it in the other.
``"cd"``
    As ``"cb"`` with the depth change of ``"cc"`` (the crossing arm moves less).

The middle frame is rendered from the pose interpolated linearly at t = 0.5 (root
position, rotation, scale and every joint angle, plus the camera of ``"crop"``) with
the depth order of A.

Degradations
------------
``"shade"``
    Pure blue (0, 0, 255) shade lines split some parts (torso, limbs, face, hair, ...)
    into a lit part and a crescent shade part; red (255, 0, 0) lines cut highlight bands
    out of two fringe tufts. Each shade/highlight area is a new part named
    ``"<parent>.shade"`` / ``"<parent>.highlight"`` with one id in all frames.
``"crop"``
    A and B are framed by different cameras (B zoomed in by 5-20 % and shifted by 6-12 %
    of the height, so the character is usually cut by the frame); the parts maps and
    ``transforms_ab`` include the camera. The middle uses the average camera.
``"width"``
    Line width varies smoothly along strokes between 0.55x and 1.7x (independently in
    each frame, also in the middle).
``"gaps"``
    Gaps 1-4 px long are cut across simple strokes (away from junctions) at random
    places in A and B, roughly one per 200-400 px of stroke. The parts maps keep the part ids in the gaps.
``"scan"``
    Off-white paper with a slight gradient, grey ink, slight blur and gaussian noise.
``"jpeg"``
    JPEG compression at quality 55-85 (encoded and decoded in memory).

``"gaps"``, ``"scan"`` and ``"jpeg"`` are applied to A and B only; the middle is the
clean target.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from ._case import character_case
from ._many import cell_spacing, many_case
from ._render import stroke_pairs
from ._types import DEGRADATIONS, KINDS, SynthCase, check_degradations, check_kind, check_seed, check_size

__all__ = sorted(
    [
        "DEGRADATIONS",
        "KINDS",
        "SynthCase",
        "generate_case",
        "generate_many_areas",
        "generate_suite",
        "stroke_pairs",
    ]
)


def _check_width(line_width: object) -> float | None:
    if line_width is None:
        return None
    if isinstance(line_width, bool) or not isinstance(line_width, (int, float)) or not (
        1.0 <= float(line_width) <= 20.0
    ):
        raise ValueError(f"line_width: expected a number in [1, 20] or None, got {line_width!r}")
    return float(line_width)


def generate_case(
    kind: str,
    *,
    seed: int,
    size: tuple[int, int] = (720, 960),
    degradations: tuple[str, ...] = (),
    line_width: float | None = None,
) -> SynthCase:
    """Generate one keyframe pair of the character with its ground truth.

    Parameters
    ----------
    kind : {"ca", "cb", "cc", "cd"}
        Kind of cut (see the module documentation).
    seed : int
        Non-negative seed; the same seed and options give identical bytes.
    size : (int, int)
        ``(height, width)`` in px, each in [64, 8192].
    degradations : tuple of str
        Names from :data:`DEGRADATIONS`, applied in that order.
    line_width : float, optional
        Line width in px; default ``3 * min(H, 0.75 * W) / 720`` (3 px at 720x960).

    Returns
    -------
    SynthCase

    Examples
    --------
    >>> case = generate_case("ca", seed=1, size=(180, 240))
    >>> case.a.shape, case.parts_a.dtype.name, case.part_names[:2]
    ((180, 240, 3), 'int32', ('line', 'background'))
    """
    kind = check_kind(kind)
    seed = check_seed(seed)
    size = check_size(size)
    degradations = check_degradations(degradations)
    width = _check_width(line_width)
    return character_case(kind, seed, size, degradations, width)


def generate_suite(
    kind: str,
    *,
    count: int,
    seed: int = 0,
    size: tuple[int, int] = (720, 960),
    degradations: tuple[str, ...] = (),
    line_width: float | None = None,
) -> Iterator[SynthCase]:
    """Generate ``count`` cases of ``kind`` with seeds ``seed, seed + 1, ...``.

    Arguments are validated before the first case is made; see :func:`generate_case`.

    Examples
    --------
    >>> [c.seed for c in generate_suite("cb", count=2, seed=5, size=(96, 128))]
    [5, 6]
    """
    kind = check_kind(kind)
    seed = check_seed(seed)
    size = check_size(size)
    degradations = check_degradations(degradations)
    width = _check_width(line_width)
    if isinstance(count, bool) or not isinstance(count, int) or count < 0:
        raise ValueError(f"count: expected a non-negative int, got {count!r}")

    def run() -> Iterator[SynthCase]:
        for i in range(count):
            yield character_case(kind, seed + i, size, degradations, width)

    return run()


def generate_many_areas(
    n_areas: int,
    *,
    seed: int,
    size: tuple[int, int] = (1080, 1920),
    line_width: float = 3.0,
) -> SynthCase:
    """Generate a pair with about ``n_areas`` closed areas (Voronoi cells), kind ``"many"``.

    The cells of a jittered grid fill a rounded sheet on the background; B is the sheet
    moved by a shift of 1-3 % of the frame, a rotation of 1-3 degrees, a scale change
    of up to 2 % and a smooth warp of about 0.1 cell. The parts maps are exact;
    ``transforms_ab`` holds, for every cell, the similarity translated so that the cell's
    Voronoi seed maps exactly (the warp's small rotation/shear is left out). The middle
    frame is the motion at t = 0.5. Meant to time matching from 50 to 1000+ areas.

    Parameters
    ----------
    n_areas : int
        Wanted number of closed areas in A (background included), at least 2; the cells
        must stay at least ``max(12, 4 * line_width)`` px wide.
    seed : int
        Non-negative seed.
    size : (int, int)
        ``(height, width)``, each in [64, 8192].
    line_width : float
        Line width in px.

    Returns
    -------
    SynthCase

    Examples
    --------
    >>> case = generate_many_areas(20, seed=0, size=(120, 160))
    >>> case.kind, case.parts_a.shape
    ('many', (120, 160))
    """
    seed = check_seed(seed)
    size = check_size(size)
    checked = _check_width(line_width)
    width = 3.0 if checked is None else checked
    if isinstance(n_areas, bool) or not isinstance(n_areas, (int, np.integer)) or n_areas < 2:
        raise ValueError(f"n_areas: expected an int >= 2, got {n_areas!r}")
    smallest = max(12.0, 4.0 * width)
    if cell_spacing(size, int(n_areas)) < smallest:
        most = 2
        while cell_spacing(size, most * 2) >= smallest:
            most *= 2
        raise ValueError(
            f"n_areas: expected at most about {most} areas for size {size} "
            f"(cells >= {smallest:g} px), got {n_areas}"
        )
    return many_case(int(n_areas), seed, size, width)
