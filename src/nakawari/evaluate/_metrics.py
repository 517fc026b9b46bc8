"""Accuracy metrics: pure functions on label maps, ground-truth maps and matchings.

Ground truth is given either as an ``(H, W, 3)`` uint8 RGB image whose pure black pixels
``(0, 0, 0)`` are line pixels (the ``gt/`` frames of the real data sets), or as an
``(H, W)`` integer map with 0 on line pixels (the part-id maps of :mod:`nakawari.synth`).
Both are turned into one integer *code* per pixel, 0 = line (RGB ``(r, g, b)`` becomes
``r * 65536 + g * 256 + b``).

Predicted areas are :attr:`nakawari.label.Labeling.labels` maps (0 = line pixel, 1..n =
area id) except for :func:`labeling_purity`, which takes :attr:`Labeling.filled`. Pixels
that are line in the prediction never count; pixels that are line in the ground truth
never count either. Ties of a majority are broken towards the smallest code (for a
carried colour: towards "no colour", i.e. against the method).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from skimage.measure import label as _cc_label

from ..match import Matching
from ..strokes import Stroke, StrokeMatching

__all__ = [
    "AreaMatchScore",
    "AreaTruth",
    "ColourTransfer",
    "LineMatchScore",
    "area_correct",
    "area_match",
    "area_truth",
    "colour_transfer_accuracy",
    "gt_codes",
    "gt_segments",
    "labeling_purity",
    "line_match",
]


def gt_codes(gt: np.ndarray, *, name: str = "gt") -> np.ndarray:
    """One int64 code per pixel of a ground-truth map, 0 on line pixels.

    Parameters
    ----------
    gt : (H, W, 3) uint8 RGB (pure black = line) or (H, W) integer map (0 = line)
    name : str
        Parameter name used in error messages.

    Examples
    --------
    >>> gt_codes(np.array([[[0, 0, 0], [1, 2, 3]]], dtype=np.uint8)).tolist()
    [[0, 66051]]
    """
    gt = np.asarray(gt)
    if gt.ndim == 3 and gt.shape[2] == 3 and gt.dtype == np.uint8:
        g = gt.astype(np.int64)
        return (g[..., 0] << 16) | (g[..., 1] << 8) | g[..., 2]
    if gt.ndim == 2 and np.issubdtype(gt.dtype, np.integer) and gt.dtype != np.bool_:
        codes = gt.astype(np.int64)
        if codes.size and codes.min() < 0:
            raise ValueError(f"{name}: expected codes >= 0, got minimum {int(codes.min())}")
        return codes
    raise ValueError(
        f"{name}: expected an (H, W, 3) uint8 RGB image or an (H, W) integer map, "
        f"got shape {gt.shape} dtype {gt.dtype}"
    )


def _check_labels(labels: np.ndarray, name: str, shape: tuple[int, ...] | None = None) -> np.ndarray:
    labels = np.asarray(labels)
    if labels.ndim != 2 or not np.issubdtype(labels.dtype, np.integer) or labels.dtype == np.bool_:
        raise ValueError(f"{name}: expected an (H, W) integer label map, got shape {labels.shape} dtype {labels.dtype}")
    if shape is not None and labels.shape != shape:
        raise ValueError(f"{name}: expected shape {shape} (that of its ground truth), got {labels.shape}")
    if labels.size and labels.min() < 0:
        raise ValueError(f"{name}: expected ids >= 0, got minimum {int(labels.min())}")
    return labels.astype(np.int64, copy=False)


def _majority(keys: np.ndarray, values: np.ndarray, n_keys: int) -> tuple[np.ndarray, np.ndarray]:
    """Most frequent value per key in 0..n_keys (ties: smallest value).

    Returns ``(majority, count)``, both (n_keys + 1,); majority is -1 for keys without values.
    """
    major = np.full(n_keys + 1, -1, dtype=np.int64)
    count = np.zeros(n_keys + 1, dtype=np.int64)
    if keys.size == 0:
        return major, count
    m = int(values.max()) + 1
    u, cnt = np.unique(keys.astype(np.int64) * m + values, return_counts=True)
    kk, vv = u // m, u % m
    order = np.lexsort((vv, -cnt, kk))
    ks = kk[order]
    first = np.r_[True, ks[1:] != ks[:-1]]
    major[ks[first]] = vv[order][first]
    count[ks[first]] = cnt[order][first]
    return major, count


def labeling_purity(filled_labels: np.ndarray, gt_rgb: np.ndarray) -> float:
    """Share of ground-truth non-line pixels whose predicted area is "theirs".

    ``purity = sum over areas k of max_c |k ∩ c| / |non-line gt pixels|``: each predicted
    area is given the majority gt colour ``c`` of its pixels, and a pixel is pure when its
    own gt colour equals that of its area. Pixels labelled 0 count as impure.

    Parameters
    ----------
    filled_labels : (H, W) int
        :attr:`nakawari.label.Labeling.filled` (every pixel labelled).
    gt_rgb : (H, W, 3) uint8 or (H, W) int
        Ground truth (see the module documentation).

    Returns
    -------
    float in [0, 1]

    Examples
    --------
    >>> gt = np.array([[1, 1, 2, 2]])
    >>> labeling_purity(np.array([[1, 1, 2, 2]]), gt), labeling_purity(np.array([[1, 1, 1, 1]]), gt)
    (1.0, 0.5)
    """
    codes = gt_codes(gt_rgb, name="gt_rgb")
    labels = _check_labels(filled_labels, "filled_labels", codes.shape)
    mask = codes != 0
    total = int(mask.sum())
    if total == 0:
        raise ValueError("gt_rgb: expected at least one non-line pixel, got none")
    lab = labels[mask]
    _, count = _majority(lab, codes[mask], int(labels.max()))
    return float(count[1:].sum()) / total


def gt_segments(gt_rgb: np.ndarray, *, min_size: int = 10) -> np.ndarray:
    """Ground-truth segments: 4-connected areas of one gt colour, lines excluded.

    Parameters
    ----------
    gt_rgb : (H, W, 3) uint8 or (H, W) int
        Ground truth (see the module documentation).
    min_size : int
        Segments smaller than this many pixels are dropped (labelled 0).

    Returns
    -------
    (H, W) int32
        Segment id 1..S per pixel in raster order of first pixel, 0 on line pixels and
        dropped segments.

    Examples
    --------
    >>> gt = np.array([[1, 1, 0, 1], [1, 1, 0, 1], [0, 0, 0, 3]])
    >>> gt_segments(gt, min_size=2).tolist()
    [[1, 1, 0, 2], [1, 1, 0, 2], [0, 0, 0, 0]]
    """
    if isinstance(min_size, bool) or not isinstance(min_size, (int, np.integer)) or min_size < 1:
        raise ValueError(f"min_size: expected an int >= 1, got {min_size!r}")
    codes = gt_codes(gt_rgb, name="gt_rgb")
    seg = _cc_label(codes, background=0, connectivity=1).astype(np.int64)
    size = np.bincount(seg.ravel())
    keep = size >= min_size
    keep[0] = False
    new = np.zeros(size.size, dtype=np.int64)
    new[keep] = np.arange(1, int(keep.sum()) + 1)
    return new[seg].astype(np.int32)


@dataclass(frozen=True)
class ColourTransfer:
    """Colour-transfer accuracy over ground-truth segments (see
    :func:`colour_transfer_accuracy`).

    Attributes
    ----------
    a_to_b, b_to_a : float
        Share of the target frame's segments whose carried colour is right.
    mean : float
        ``(a_to_b + b_to_a) / 2``.
    segments_a, segments_b : int
        Number of gt segments of A and of B.
    correct_a_to_b, correct_b_to_a : int
        Right segments of B (carried from A) and of A (carried from B).
    """

    a_to_b: float
    b_to_a: float
    mean: float
    segments_a: int
    segments_b: int
    correct_a_to_b: int
    correct_b_to_a: int


def _transfer(
    lab_src: np.ndarray,
    codes_src: np.ndarray,
    n_src: int,
    lab_dst: np.ndarray,
    codes_dst: np.ndarray,
    n_dst: int,
    partner: np.ndarray,
) -> tuple[int, int]:
    """(correct, total) segments of the target after carrying colours along ``partner``."""
    mask = (lab_src > 0) & (codes_src > 0)
    colour, _ = _majority(lab_src[mask], codes_src[mask], n_src)  # -1: area without gt pixels
    carried = np.full(n_dst + 1, -1, dtype=np.int64)  # -1: no colour
    has = partner > 0
    carried[has] = colour[partner[has]]
    seg = gt_segments(codes_dst)
    n_seg = int(seg.max())
    if n_seg == 0:
        raise ValueError("gt: expected at least one ground-truth segment of >= 10 px in the target frame, got none")
    m = (seg > 0) & (lab_dst > 0)
    seg_m = seg[m].astype(np.int64)
    vote, _ = _majority(seg_m, carried[lab_dst[m]] + 1, n_seg)  # 0 = no colour
    own = np.zeros(n_seg + 1, dtype=np.int64)
    own[seg_m] = codes_dst[m]
    right = (vote[1:] > 0) & (vote[1:] - 1 == own[1:])  # segments without predicted pixels: wrong
    return int(right.sum()), n_seg


def colour_transfer_accuracy(
    labels_a: np.ndarray,
    gt_a: np.ndarray,
    labels_b: np.ndarray,
    gt_b: np.ndarray,
    matching: Matching,
) -> ColourTransfer:
    """Segment accuracy of a correspondence by colour transfer, both directions.

    A->B: each predicted area of A gets the majority gt colour of its pixels; the colour
    is carried along ``matching`` to the partner area in B (:meth:`Matching.b_to_a`);
    areas of B without a partner carry "no colour", which is wrong. A gt segment of B
    (:func:`gt_segments`) is right when the majority carried colour of its pixels equals
    its gt colour. ``a_to_b = right segments of B / segments of B``; B->A likewise, and
    ``mean`` is their average.

    Parameters
    ----------
    labels_a, labels_b : (H, W) int
        :attr:`nakawari.label.Labeling.labels` (0 = line, never counted).
    gt_a, gt_b : (H, W, 3) uint8 or (H, W) int
        Ground truth of the same shape as the labels.
    matching : Matching
        The predicted correspondence.

    Returns
    -------
    ColourTransfer

    Examples
    --------
    >>> lab = np.array([[1, 1, 0, 2, 2]] * 5)
    >>> gt = np.array([[5, 5, 0, 7, 7]] * 5)
    >>> m = Matching(np.array([[1, 1], [2, 2]]), np.ones(2), np.zeros(2, bool), 2, 2, "x")
    >>> colour_transfer_accuracy(lab, gt, lab, gt, m).mean
    1.0
    """
    codes_a = gt_codes(gt_a, name="gt_a")
    codes_b = gt_codes(gt_b, name="gt_b")
    la = _check_labels(labels_a, "labels_a", codes_a.shape)
    lb = _check_labels(labels_b, "labels_b", codes_b.shape)
    _check_matching(matching, int(la.max()), int(lb.max()))
    ok_b, seg_b = _transfer(la, codes_a, matching.n_a, lb, codes_b, matching.n_b, matching.b_to_a())
    ok_a, seg_a = _transfer(lb, codes_b, matching.n_b, la, codes_a, matching.n_a, matching.a_to_b())
    ab, ba = ok_b / seg_b, ok_a / seg_a
    return ColourTransfer(
        a_to_b=ab,
        b_to_a=ba,
        mean=(ab + ba) / 2.0,
        segments_a=seg_a,
        segments_b=seg_b,
        correct_a_to_b=ok_b,
        correct_b_to_a=ok_a,
    )


def _check_matching(matching: Matching, max_a: int, max_b: int) -> None:
    if not isinstance(matching, Matching):
        raise ValueError(f"matching: expected a Matching, got {type(matching).__name__}")
    if max_a > matching.n_a or max_b > matching.n_b:
        raise ValueError(
            f"matching: expected n_a >= {max_a} and n_b >= {max_b} (the largest label ids), "
            f"got n_a={matching.n_a}, n_b={matching.n_b}"
        )


@dataclass(frozen=True)
class AreaTruth:
    """The true part of every predicted area of two frames (synthetic cases).

    Attributes
    ----------
    a, b : (n + 1,) int64
        ``a[k]`` is the majority part id of the pixels of area ``k`` of A (line pixels of
        either map excluded); 0 when the area lies entirely on true line pixels (a
        spurious area, which has no true partner). Index 0 is unused (0).
    """

    a: np.ndarray
    b: np.ndarray


def _truth_of(labels: np.ndarray, parts: np.ndarray, n: int, name: str) -> np.ndarray:
    codes = gt_codes(parts, name=name)
    if codes.ndim != 2:
        raise ValueError(f"{name}: expected an (H, W) part-id map, got shape {codes.shape}")
    mask = (labels > 0) & (codes > 0)
    major, _ = _majority(labels[mask], codes[mask], n)
    major[major < 0] = 0
    major[0] = 0
    return major


def area_truth(
    labels_a: np.ndarray,
    parts_a: np.ndarray,
    labels_b: np.ndarray,
    parts_b: np.ndarray,
    *,
    n_a: int | None = None,
    n_b: int | None = None,
) -> AreaTruth:
    """Majority part id of every predicted area of A and B (see :class:`AreaTruth`).

    Parameters
    ----------
    labels_a, labels_b : (H, W) int
        :attr:`nakawari.label.Labeling.labels` (0 = line).
    parts_a, parts_b : (H, W) int
        Part-id maps of a :class:`nakawari.synth.SynthCase` (0 = line).
    n_a, n_b : int, optional
        Number of areas (default: the largest label id).

    Examples
    --------
    >>> area_truth(np.array([[1, 1, 2]]), np.array([[4, 4, 0]]), np.array([[1]]), np.array([[4]])).a.tolist()
    [0, 4, 0]
    """
    pa, pb = np.asarray(parts_a), np.asarray(parts_b)
    la = _check_labels(labels_a, "labels_a", pa.shape[:2])
    lb = _check_labels(labels_b, "labels_b", pb.shape[:2])
    n_a = int(la.max()) if n_a is None else int(n_a)
    n_b = int(lb.max()) if n_b is None else int(n_b)
    if n_a < int(la.max()) or n_b < int(lb.max()):
        raise ValueError(f"n_a, n_b: expected >= the largest label ids {int(la.max())}, {int(lb.max())}, got {n_a}, {n_b}")
    return AreaTruth(a=_truth_of(la, pa, n_a, "parts_a"), b=_truth_of(lb, pb, n_b, "parts_b"))


def _check_truth(matching: Matching, truth: AreaTruth) -> None:
    if not isinstance(matching, Matching):
        raise ValueError(f"matching: expected a Matching, got {type(matching).__name__}")
    if len(truth.a) != matching.n_a + 1 or len(truth.b) != matching.n_b + 1:
        raise ValueError(
            f"truth: expected {matching.n_a + 1} and {matching.n_b + 1} entries (n + 1 of the matching), "
            f"got {len(truth.a)} and {len(truth.b)}"
        )


def _side_correct(partner: np.ndarray, own: np.ndarray, other: np.ndarray, back: np.ndarray) -> np.ndarray:
    """Right areas of one side; see :func:`area_correct`."""
    n = len(own) - 1
    ok = np.zeros(n + 1, dtype=bool)
    # part p of the other side is "used up" when each of its areas has a partner of part p
    other_ok = (back > 0) & (own[back] == other)
    other_ok[0] = True
    saturated: dict[int, bool] = {}
    for k in range(1, len(other)):
        p = int(other[k])
        saturated[p] = saturated.get(p, True) and bool(other_ok[k])
    for k in range(1, n + 1):
        p, q = int(own[k]), int(partner[k])
        if q > 0:
            ok[k] = p != 0 and int(other[q]) == p
        else:
            ok[k] = p == 0 or saturated.get(p, True)
    return ok


def area_correct(matching: Matching, truth: AreaTruth) -> tuple[np.ndarray, np.ndarray]:
    """Which areas of A and of B are matched right.

    An area of part ``p`` with a partner is right when ``p != 0`` and the partner's part
    is ``p``. An area without a partner is right when ``p == 0`` (spurious) or when no
    area of part ``p`` of the other frame is left to match it to: every such area has a
    partner of part ``p`` (true in particular when part ``p`` does not appear there).
    Partners are the best-scoring ones (:meth:`Matching.a_to_b`, :meth:`Matching.b_to_a`).

    Returns
    -------
    ok_a : (n_a + 1,) bool
        ``ok_a[k]`` for area ``k`` of A; index 0 is False.
    ok_b : (n_b + 1,) bool
    """
    _check_truth(matching, truth)
    a2b, b2a = matching.a_to_b(), matching.b_to_a()
    ta, tb = np.asarray(truth.a), np.asarray(truth.b)
    ok_a = _side_correct(a2b, ta, tb, b2a)
    ok_b = _side_correct(b2a, tb, ta, a2b)
    ok_a[0] = ok_b[0] = False
    return ok_a, ok_b


@dataclass(frozen=True)
class AreaMatchScore:
    """AreaMatch = ((A_n + B_n) - mismatched) / (A_n + B_n)."""

    accuracy: float
    mismatched: int
    n_a: int
    n_b: int


def area_match(matching: Matching, truth: AreaTruth) -> AreaMatchScore:
    """The paper's AreaMatch: ``((A_n + B_n) - mismatched) / (A_n + B_n)``.

    ``A_n``, ``B_n`` are the numbers of predicted areas; ``mismatched`` counts the areas of
    both frames that :func:`area_correct` finds wrong.

    Examples
    --------
    >>> t = AreaTruth(np.array([0, 3, 4]), np.array([0, 3, 4]))
    >>> swap = Matching(np.array([[1, 2], [2, 1]]), np.ones(2), np.zeros(2, bool), 2, 2, "x")
    >>> area_match(swap, t)
    AreaMatchScore(accuracy=0.0, mismatched=4, n_a=2, n_b=2)
    """
    ok_a, ok_b = area_correct(matching, truth)
    total = matching.n_a + matching.n_b
    if total == 0:
        raise ValueError("matching: expected at least one area, got n_a = n_b = 0")
    wrong = (matching.n_a - int(ok_a[1:].sum())) + (matching.n_b - int(ok_b[1:].sum()))
    return AreaMatchScore(accuracy=(total - wrong) / total, mismatched=wrong, n_a=matching.n_a, n_b=matching.n_b)


@dataclass(frozen=True)
class LineMatchScore:
    """LineMatch = ((A_n + B_n) - mismatched) / (A_n + B_n) over closed strokes."""

    accuracy: float
    mismatched: int
    n_a: int
    n_b: int


def _stroke_partners(pairs: np.ndarray, scores: np.ndarray, side: int) -> dict[int, int]:
    best: dict[int, tuple[float, int]] = {}
    for (a, b), s in zip(np.asarray(pairs).reshape(-1, 2).tolist(), np.asarray(scores).tolist()):
        k, other = (a, b) if side == 0 else (b, a)
        if k not in best or s > best[k][0]:
            best[k] = (s, other)
    return {k: v[1] for k, v in best.items()}


def line_match(
    stroke_matching: StrokeMatching,
    strokes_a: tuple[Stroke, ...],
    strokes_b: tuple[Stroke, ...],
    truth: AreaTruth,
) -> LineMatchScore:
    """The paper's LineMatch on a synthetic case.

    Only closed strokes (between two different areas) count. The true identity of a
    stroke between areas ``(i, j)`` is the unordered pair of their true parts
    ``{truth[i], truth[j]}``. A stroke is right when its (best-scoring) partner has the
    same identity; a stroke without a partner is a mismatch, as in the paper.
    ``LineMatch = ((A_n + B_n) - mismatched) / (A_n + B_n)``.

    Parameters
    ----------
    stroke_matching : StrokeMatching
    strokes_a, strokes_b : tuple of Stroke
    truth : AreaTruth
        From :func:`area_truth` on the same labelings.

    Returns
    -------
    LineMatchScore
    """
    ta, tb = np.asarray(truth.a), np.asarray(truth.b)

    def identities(strokes: tuple[Stroke, ...], t: np.ndarray, name: str) -> dict[int, tuple[int, int]]:
        out = {}
        for s in strokes:
            if s.is_open:
                continue
            i, j = s.regions
            if not (0 < i < len(t) and 0 < j < len(t)):
                raise ValueError(f"{name}: stroke {s.id} bounds areas {s.regions}, expected ids 1..{len(t) - 1}")
            p, q = int(t[i]), int(t[j])
            out[s.id] = (min(p, q), max(p, q))
        return out

    id_a = identities(strokes_a, ta, "strokes_a")
    id_b = identities(strokes_b, tb, "strokes_b")
    total = len(id_a) + len(id_b)
    if total == 0:
        raise ValueError("strokes_a, strokes_b: expected at least one closed stroke, got none")
    a2b = _stroke_partners(stroke_matching.pairs, stroke_matching.scores, 0)
    b2a = _stroke_partners(stroke_matching.pairs, stroke_matching.scores, 1)
    right = sum(1 for k, v in id_a.items() if id_b.get(a2b.get(k, 0)) == v)
    right += sum(1 for k, v in id_b.items() if id_a.get(b2a.get(k, 0)) == v)
    return LineMatchScore(accuracy=right / total, mismatched=total - right, n_a=len(id_a), n_b=len(id_b))
