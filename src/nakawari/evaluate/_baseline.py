"""The naive baseline: match areas by pixel overlap at the same coordinates."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..label import Labeling
from ..match import Constraints, Matching
from ..match import one_to_one

__all__ = ["OVERLAP", "overlap_match", "overlap_solver"]

#: Name of the overlap baseline among the evaluated methods.
OVERLAP = "overlap"


def overlap_match(la: Labeling, lb: Labeling, *, constraints: Constraints | None = None) -> Matching:
    """Match each area to the area of the other frame it overlaps most (no motion model).

    Both label maps are laid on top of each other with their top-left corners together
    (frames of different sizes are compared over their common part). Every pair of areas
    ``(a, b)`` that shares pixels proposes itself with the number of shared non-line
    pixels as its score; proposals are accepted best first, each area once, after the
    user's forced pairs (the same one-to-one rule as the paper's matcher).

    Parameters
    ----------
    la, lb : Labeling
    constraints : Constraints, optional
        Honoured like by every matcher.

    Returns
    -------
    Matching
        ``method == "overlap"``; scores are shared pixel counts.

    Examples
    --------
    >>> from nakawari.label import label_areas
    >>> img = np.full((20, 20, 3), 255, np.uint8); img[:, 9:11] = 0
    >>> lab = label_areas(img)
    >>> overlap_match(lab, lab).pairs.tolist()
    [[1, 1], [2, 2]]
    """
    return overlap_solver(la, lb)(constraints if constraints is not None else Constraints())


def overlap_solver(la: Labeling, lb: Labeling) -> Callable[[Constraints], Matching]:
    """``solve(constraints) -> Matching`` of :func:`overlap_match`, counting overlaps once.

    Examples
    --------
    >>> from nakawari.label import label_areas
    >>> img = np.full((20, 20, 3), 255, np.uint8); img[:, 9:11] = 0
    >>> lab = label_areas(img)
    >>> overlap_solver(lab, lab)(Constraints(forced=((1, 2),))).pairs.tolist()
    [[1, 2]]
    """
    h = min(la.labels.shape[0], lb.labels.shape[0])
    w = min(la.labels.shape[1], lb.labels.shape[1])
    a = la.labels[:h, :w].astype(np.int64).ravel()
    b = lb.labels[:h, :w].astype(np.int64).ravel()
    both = (a > 0) & (b > 0)
    key, count = np.unique(a[both] * (lb.n + 1) + b[both], return_counts=True)
    proposals = [
        (float(c), int(k // (lb.n + 1)), int(k % (lb.n + 1))) for k, c in zip(key.tolist(), count.tolist())
    ]

    def solve(constraints: Constraints) -> Matching:
        constraints.validate(la.n, lb.n)
        return one_to_one(proposals, la.n, lb.n, constraints, OVERLAP)

    return solve
