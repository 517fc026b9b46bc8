"""Stage 3: closed-area correspondence between two keyframes.

Features are computed once per pair (:func:`pair_features`); :func:`match` then solves,
and can re-solve with user :class:`Constraints` without recomputing them.
"""

from __future__ import annotations

from ..depth import DepthOrder
from ..label import Labeling
from ._features import FrameFeatures, PairFeatures, frame_features, pair_features
from ._global import MotionFeatures, MotionParams, motion_match
from ._greedy import GreedyParams, greedy_match
from ._types import Constraints, Matching, one_to_one

__all__ = sorted(
    [
        "DEFAULT_METHOD",
        "METHODS",
        "Constraints",
        "FrameFeatures",
        "GreedyParams",
        "Matching",
        "MotionFeatures",
        "MotionParams",
        "PairFeatures",
        "frame_features",
        "greedy_match",
        "match",
        "motion_match",
        "one_to_one",
        "pair_features",
    ]
)

#: Matching methods: the paper's three variants, then nakawari's own.
METHODS = ("s", "sc", "scd", "motion")
#: The method used when none is named.
DEFAULT_METHOD = "motion"


def match(
    la: Labeling,
    lb: Labeling,
    features: PairFeatures,
    *,
    method: str = DEFAULT_METHOD,
    depth_a: DepthOrder | None = None,
    depth_b: DepthOrder | None = None,
    constraints: Constraints | None = None,
) -> Matching:
    """Match the closed areas of two frames with the named method.

    Parameters
    ----------
    la, lb : Labeling
        The frames' labelings.
    features : PairFeatures
        Precomputed pair features (reuse them when re-solving after a correction).
    method : str
        One of :data:`METHODS`.
    depth_a, depth_b : DepthOrder, optional
        Depth context of each frame (used by ``"scd"``).
    constraints : Constraints, optional
        User corrections to honour.

    Returns
    -------
    Matching
    """
    constraints = constraints if constraints is not None else Constraints()
    if method in ("s", "sc", "scd"):
        return greedy_match(
            la, lb, features, mode=method, depth_a=depth_a, depth_b=depth_b, constraints=constraints
        )
    if method == "motion":
        return motion_match(la, lb, features.motion, constraints=constraints)
    raise ValueError(f"method: expected one of {', '.join(METHODS)}, got {method!r}")
