"""A simulated user who corrects area matches until every area is right."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..label import Labeling
from ..match import Constraints, Matching
from ._metrics import AreaTruth, area_correct, area_match

__all__ = ["CorrectionRun", "corrections_to_complete"]


@dataclass(frozen=True)
class CorrectionRun:
    """The outcome of :func:`corrections_to_complete`.

    Attributes
    ----------
    count : int
        Corrections made.
    complete : bool
        True when every area was right at the end (False: the cap was reached).
    accuracy : tuple of float
        AreaMatch before any correction and after each one (``count + 1`` values).
    constraints : Constraints
        All corrections made, as the matcher saw them last.
    matching : Matching
        The final matching.
    """

    count: int
    complete: bool
    accuracy: tuple[float, ...]
    constraints: Constraints
    matching: Matching


def _pick_partner(
    k: int, part: int, truth_other: np.ndarray, ok_other: np.ndarray, forced_other: set[int], c_own: np.ndarray, c_other: np.ndarray
) -> int:
    """The true partner of wrong area ``k``: an area of the other frame with the same part,
    not in a forced pair and wrong now (nearest centroid first, then the smaller id); 0
    when there is none -- then ``k`` is a surplus piece, or spurious, and gets "no match"."""
    if part == 0:
        return 0
    cands = [j for j in np.flatnonzero(truth_other == part).tolist() if j > 0 and j not in forced_other and not ok_other[j]]
    if not cands:
        return 0
    d = np.hypot(*(c_other[np.array(cands) - 1] - c_own[k - 1]).T)
    return min(zip(d.tolist(), cands))[1]


def _check_honoured(m: Matching, forced: list[tuple[int, int]], un_a: list[int], un_b: list[int]) -> None:
    pairs = {tuple(p) for p in m.pairs.tolist()}
    used_a, used_b = {a for a, _ in pairs}, {b for _, b in pairs}
    broken = [f"forced pair {p}" for p in forced if p not in pairs]
    broken += [f"no-match area {k} of A" for k in un_a if k in used_a]
    broken += [f"no-match area {k} of B" for k in un_b if k in used_b]
    if broken:
        raise ValueError(f"solve: expected a matching that honours the constraints, got one that breaks {broken[0]}")


def corrections_to_complete(
    solve: Callable[[Constraints], Matching],
    la: Labeling,
    lb: Labeling,
    truth: AreaTruth,
    *,
    max_corrections: int | None = None,
) -> CorrectionRun:
    """Count the corrections a user makes until every area match is right.

    The simulated user looks at the current matching, takes the wrong area (by
    :func:`area_correct`) with the most pixels (ties: A before B, then the smaller id) and
    corrects it. It forces the area's true partner: an area of the other frame with the
    same true part that is not in a forced pair and is wrong now (nearest centroid
    first; an earlier "no match" on it is lifted). When there is none -- the area is
    spurious, or a surplus piece of a part that is split into more areas in its frame
    than in the other -- it marks the area "no match". The matcher then re-solves with
    all corrections so far (:class:`~nakawari.match.Constraints`). A forced pair is right
    for good, and an area is marked at most once before it is forced, so the loop ends;
    ``max_corrections`` is a safety cap.

    Synthetic cases only: the truth is the exact part of each area (:func:`area_truth`);
    the colours of real ground truth are semantic, not instances, and give no true
    partner.

    Parameters
    ----------
    solve : callable
        ``solve(constraints) -> Matching``; it should reuse precomputed pair features.
        It must honour the constraints (ValueError otherwise).
    la, lb : Labeling
        The labelings the matching refers to (for area sizes and centroids).
    truth : AreaTruth
    max_corrections : int, optional
        Safety cap (default ``n_a + n_b``, the number of areas).

    Returns
    -------
    CorrectionRun
    """
    cap = la.n + lb.n if max_corrections is None else max_corrections
    if isinstance(cap, bool) or not isinstance(cap, (int, np.integer)) or cap < 0:
        raise ValueError(f"max_corrections: expected an int >= 0 or None, got {max_corrections!r}")
    size_a, size_b = la.areas, lb.areas
    ca, cb = la.centroids, lb.centroids
    ta, tb = np.asarray(truth.a), np.asarray(truth.b)
    forced: list[tuple[int, int]] = []
    un_a: list[int] = []
    un_b: list[int] = []
    constraints = Constraints()
    m = solve(constraints)
    acc = [area_match(m, truth).accuracy]
    count = 0
    while True:
        ok_a, ok_b = area_correct(m, truth)
        wrong = [(-int(size_a[k - 1]), 0, k) for k in range(1, la.n + 1) if not ok_a[k]]
        wrong += [(-int(size_b[k - 1]), 1, k) for k in range(1, lb.n + 1) if not ok_b[k]]
        if not wrong or count >= cap:
            return CorrectionRun(
                count=count, complete=not wrong, accuracy=tuple(acc), constraints=constraints, matching=m
            )
        _, side, k = min(wrong)
        if side == 0:
            j = _pick_partner(k, int(ta[k]), tb, ok_b, {b for _, b in forced}, ca, cb)
            pair = (k, j)
        else:
            j = _pick_partner(k, int(tb[k]), ta, ok_a, {a for a, _ in forced}, cb, ca)
            pair = (j, k)
        if j:
            forced.append(pair)
            un_a = [x for x in un_a if x != pair[0]]
            un_b = [x for x in un_b if x != pair[1]]
        elif side == 0:
            un_a.append(k)
        else:
            un_b.append(k)
        constraints = Constraints(forced=tuple(forced), unmatched_a=tuple(un_a), unmatched_b=tuple(un_b))
        m = solve(constraints)
        _check_honoured(m, forced, un_a, un_b)
        count += 1
        acc.append(area_match(m, truth).accuracy)
