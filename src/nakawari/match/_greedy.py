"""The paper's greedy matcher (methods ``s``, ``sc``, ``scd``).

Reading of the paper, where it is ambiguous:

* ``N(a_i, b_j)`` is ``1 + `` the number of good AKAZE matches between the two areas
  (see :mod:`._features`). The ``+1`` keeps featureless areas (most small flat areas of
  line art) rankable by ``S`` and ``R`` instead of scoring 0 for every partner.
* ``S`` is ``min(area) / max(area)``, in (0, 1].
* ``PS(a_i)``, the tentative score, is the seed score ``max_j N S`` of ``a_i``.
* ``R = (1 + ((a - AngleDef) / a)^2) (1 + Situation / s)``. ``AngleDef`` is the
  difference in degrees, folded into [0, 180], between the direction from the seed to the
  candidate in A and in B. ``a = 180`` maps that range onto a factor from 2 (same
  direction) to 1 (opposite). ``Situation`` is 1 when the depth relation of (seed,
  candidate) is the same in A and B (both in front, both behind, or both unknown) and 0
  otherwise; ``s = 2`` makes agreement worth a factor 1.5, less than a perfect angle (2),
  because the paper finds depth estimates unreliable (SCD < SC on three of four cuts).
* Propagation: the seed's neighbours in A are scored against the seed's neighbours in B
  with ``Score = PS N S R``; each area keeps its best-scoring candidate. The next seed is
  the best candidate pair not yet treated as a seed. When the frontier is exhausted, the
  area not yet scored with the highest ``PS`` seeds a new component. The loop ends when
  every area has been scored at least once and no untreated candidate remains.
* "Swap A and B and update": the loop runs again from B to A; the proposals of both
  directions are merged and accepted best first, one to one.
* ``s`` (shape only) skips propagation: all pairs are accepted by ``N S`` alone, best
  first, one to one.
* ``sc`` drops the ``Situation`` factor; ``scd`` keeps it.
"""

from __future__ import annotations

import heapq
from dataclasses import dataclass

import numpy as np

from ..depth import DepthOrder
from ..label import Labeling
from ._features import PairFeatures
from ._types import Constraints, Matching, one_to_one

__all__ = ["GreedyParams", "greedy_match"]


@dataclass(frozen=True)
class GreedyParams:
    """Constants of the paper's ``R`` term that the paper leaves unstated.

    Attributes
    ----------
    angle_scale : float
        ``a`` in degrees (default 180).
    situation_scale : float
        ``s`` (default 2).
    """

    angle_scale: float = 180.0
    situation_scale: float = 2.0

    def __post_init__(self) -> None:
        if self.angle_scale <= 0:
            raise ValueError(f"angle_scale: expected > 0, got {self.angle_scale!r}")
        if self.situation_scale <= 0:
            raise ValueError(f"situation_scale: expected > 0, got {self.situation_scale!r}")


def _neighbour_lists(lab: Labeling) -> list[list[int]]:
    out: list[list[int]] = [[] for _ in range(lab.n + 1)]
    for i, j, _ in lab.adjacency.tolist():
        out[i].append(j)
        out[j].append(i)
    return out


def _angles(lab: Labeling) -> np.ndarray:
    c = lab.centroids
    d = c[None, :, :] - c[:, None, :]
    ang = np.degrees(np.arctan2(-d[..., 0], d[..., 1])) % 360.0
    return np.pad(ang, ((1, 0), (1, 0)))  # 1-based ids


def _one_direction(
    la: Labeling,
    lb: Labeling,
    ns: np.ndarray,
    depth_a: DepthOrder | None,
    depth_b: DepthOrder | None,
    params: GreedyParams,
    forced: list[tuple[int, int]],
) -> list[tuple[float, int, int]]:
    """Greedy propagation from A to B. ``ns`` is (n_a+1, n_b+1) N*S, 0 where not allowed."""
    n_a = la.n
    ps = ns.max(axis=1)
    cand = ns.argmax(axis=1)
    nb_a, nb_b = _neighbour_lists(la), _neighbour_lists(lb)
    ang_a, ang_b = _angles(la), _angles(lb)
    best_score = np.zeros(n_a + 1)
    best_b = np.zeros(n_a + 1, dtype=np.int64)
    scored = np.zeros(n_a + 1, dtype=bool)
    scored[0] = True
    treated: set[tuple[int, int]] = set()
    heap: list[tuple[float, int, int]] = []  # (-score, a, b) candidates, lazily invalidated
    unscored = sorted(range(1, n_a + 1), key=lambda i: (-ps[i], i))  # seeds of new components
    pending = list(forced)
    while True:
        seed = None
        if pending:
            seed = pending.pop(0)
        while seed is None and heap:
            neg, i, j = heapq.heappop(heap)
            if best_b[i] == j and -neg == best_score[i] and (i, j) not in treated:
                seed = (i, j)
        while seed is None and unscored:
            i = unscored.pop(0)
            if not scored[i] and ps[i] > 0:
                seed = (i, int(cand[i]))
                best_score[i], best_b[i] = ps[i] * ps[i], int(cand[i])
                scored[i] = True
        if seed is None:
            break
        treated.add(seed)
        sa, sb = seed
        for ai in nb_a[sa]:
            row = ns[ai]
            for bj in nb_b[sb]:
                if row[bj] <= 0:
                    continue
                diff = abs(ang_a[sa, ai] - ang_b[sb, bj]) % 360.0
                diff = min(diff, 360.0 - diff)
                r = 1.0 + ((params.angle_scale - diff) / params.angle_scale) ** 2
                if depth_a is not None and depth_b is not None:
                    same = depth_a.relation(sa, ai) == depth_b.relation(sb, bj)
                    r *= 1.0 + (1.0 if same else 0.0) / params.situation_scale
                score = ps[ai] * row[bj] * r
                if score > best_score[ai]:
                    best_score[ai], best_b[ai] = score, bj
                    heapq.heappush(heap, (-score, ai, bj))
            scored[ai] = True
    return [(float(best_score[i]), i, int(best_b[i])) for i in range(1, n_a + 1) if best_b[i] > 0]


def greedy_match(
    la: Labeling,
    lb: Labeling,
    features: PairFeatures,
    *,
    mode: str = "scd",
    depth_a: DepthOrder | None = None,
    depth_b: DepthOrder | None = None,
    constraints: Constraints = Constraints(),
    params: GreedyParams = GreedyParams(),
) -> Matching:
    """Match closed areas with the paper's greedy algorithm.

    Parameters
    ----------
    la, lb : Labeling
        The two frames.
    features : PairFeatures
        From :func:`nakawari.match.pair_features`.
    mode : {"s", "sc", "scd"}
        Shape only; shape and connection; shape, connection and depth.
    depth_a, depth_b : DepthOrder, optional
        Required for ``"scd"``.
    constraints : Constraints
        User corrections; forced pairs also seed the propagation.
    params : GreedyParams
        The ``a`` and ``s`` constants.

    Returns
    -------
    Matching
    """
    if mode not in ("s", "sc", "scd"):
        raise ValueError(f"mode: expected 's', 'sc' or 'scd', got {mode!r}")
    if mode == "scd" and (depth_a is None or depth_b is None):
        raise ValueError("depth_a, depth_b: required for mode 'scd', got None")
    constraints.validate(la.n, lb.n)
    ns = np.zeros((la.n + 1, lb.n + 1))
    ns[1:, 1:] = (features.matches + 1.0) * features.ratio
    for a, b in constraints.forbidden:
        ns[a, b] = 0.0
    for a in constraints.unmatched_a:
        ns[a, :] = 0.0
    for b in constraints.unmatched_b:
        ns[:, b] = 0.0
    for a, b in constraints.forced:
        ns[a, :] = 0.0
        ns[:, b] = 0.0
    forced = list(constraints.forced)
    if mode == "s":
        # no connection cue: every pair competes on its shape score alone, best first
        ii, jj = np.nonzero(ns > 0)
        proposals = list(zip(ns[ii, jj].tolist(), ii.tolist(), jj.tolist()))
    else:
        da, db = (depth_a, depth_b) if mode == "scd" else (None, None)
        proposals = _one_direction(la, lb, ns, da, db, params, forced)
        back = _one_direction(lb, la, ns.T.copy(), db, da, params, [(b, a) for a, b in forced])
        proposals += [(s, a, b) for s, b, a in back]
    return one_to_one(proposals, la.n, lb.n, constraints, mode)
