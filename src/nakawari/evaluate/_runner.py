"""Run matching methods over data sets and summarise the scores as the paper's tables.

Each frame is analysed once (:func:`nakawari.pipeline.analyse_frame`) and its pair
features once (:func:`nakawari.pipeline.pair_of`); every method then reuses them.
Nothing here touches the disk: frames come in as arrays.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from ..io import InputError
from ..match import Constraints, Matching, PairFeatures
from ..pipeline import Frame, analyse_frame, correspond, pair_of
from ..strokes import match_strokes
from ._baseline import OVERLAP, overlap_solver
from ._corrections import corrections_to_complete
from ._metrics import (
    AreaMatchScore,
    ColourTransfer,
    LineMatchScore,
    area_match,
    area_truth,
    colour_transfer_accuracy,
    gt_segments,
    labeling_purity,
    line_match,
)

__all__ = [
    "FrameScore",
    "PairScore",
    "check_methods",
    "evaluate_cases",
    "evaluate_sequence",
    "method_names",
    "score_pair",
    "solver",
]

Step = Callable[[str], None]


@dataclass(frozen=True)
class FrameScore:
    """Labeling quality of one frame: areas found, gt segments, :func:`labeling_purity`."""

    dataset: str
    name: str
    areas: int
    segments: int
    purity: float


@dataclass(frozen=True)
class PairScore:
    """The scores of one method on one pair of frames.

    ``area``, ``line`` and ``corrections`` exist for synthetic cases only (None on real
    data). ``complete`` is False when the simulated user hit the cap.
    """

    dataset: str
    pair: str
    method: str
    n_a: int
    n_b: int
    matched: int
    colour: ColourTransfer
    area: AreaMatchScore | None = None
    line: LineMatchScore | None = None
    corrections: int | None = None
    complete: bool | None = None


def method_names() -> tuple[str, ...]:
    """Every method :func:`score_pair` accepts: :data:`nakawari.match.METHODS` and ``"overlap"``."""
    from .. import match as _match

    return (*_match.METHODS, OVERLAP)


def check_methods(methods: Sequence[str]) -> tuple[str, ...]:
    """Validate method names; returns them as a tuple without duplicates, in order."""
    known = method_names()
    out: list[str] = []
    for m in methods:
        if m not in known:
            raise ValueError(f"methods: expected names from {', '.join(known)}, got {m!r}")
        if m not in out:
            out.append(m)
    if not out:
        raise ValueError(f"methods: expected at least one of {', '.join(known)}, got none")
    return tuple(out)


def solver(method: str, fa: Frame, fb: Frame, features: PairFeatures) -> Callable[[Constraints], Matching]:
    """``solve(constraints) -> Matching`` for one method on one analysed pair.

    The pair features are computed by the caller once and reused on every call.
    """
    check_methods([method])
    if method == OVERLAP:
        return overlap_solver(fa.labeling, fb.labeling)
    return lambda c: correspond(fa, fb, method=method, constraints=c, features=features).matching


def score_pair(
    fa: Frame,
    fb: Frame,
    method: str,
    *,
    features: PairFeatures,
    gt_a: np.ndarray,
    gt_b: np.ndarray,
    parts: tuple[np.ndarray, np.ndarray] | None = None,
    corrections: bool = True,
    dataset: str = "",
    pair: str = "",
) -> PairScore:
    """Score one method on one analysed pair.

    Parameters
    ----------
    fa, fb : Frame
        Analysed frames.
    method : str
        A name from :func:`method_names`.
    features : PairFeatures
        ``pair_of(fa, fb)``, shared by all methods.
    gt_a, gt_b : array
        Ground truth for the colour transfer (RGB with black lines, or part-id maps).
    parts : (parts_a, parts_b), optional
        Exact part-id maps (synthetic cases): adds AreaMatch, LineMatch and, with
        ``corrections``, the corrections to complete.
    """
    check_methods([method])
    la, lb = fa.labeling, fb.labeling
    if method == OVERLAP:
        m = overlap_solver(la, lb)(Constraints())
        sm = match_strokes(fa.strokes, fb.strokes, m, la, lb)
    else:
        result = correspond(fa, fb, method=method, features=features)
        m, sm = result.matching, result.strokes
    colour = colour_transfer_accuracy(la.labels, gt_a, lb.labels, gt_b, m)
    score = PairScore(dataset=dataset, pair=pair, method=method, n_a=la.n, n_b=lb.n, matched=len(m.pairs), colour=colour)
    if parts is None:
        return score
    truth = area_truth(la.labels, parts[0], lb.labels, parts[1], n_a=la.n, n_b=lb.n)
    count = complete = None
    if corrections:
        run = corrections_to_complete(solver(method, fa, fb, features), la, lb, truth)
        count, complete = run.count, run.complete
    return PairScore(
        dataset=dataset,
        pair=pair,
        method=method,
        n_a=la.n,
        n_b=lb.n,
        matched=len(m.pairs),
        colour=colour,
        area=area_match(m, truth),
        line=line_match(sm, fa.strokes, fb.strokes, truth),
        corrections=count,
        complete=complete,
    )


def _analyse(name: str, image: np.ndarray, gt: np.ndarray, preset: str) -> Frame:
    if np.asarray(gt).shape[:2] != image.shape[:2]:
        raise InputError(f"{name}: ground truth is {gt.shape[1]}x{gt.shape[0]}, the frame {image.shape[1]}x{image.shape[0]}")
    try:
        return analyse_frame(image, preset=preset)
    except ValueError as err:
        raise InputError(f"{name}: {err}") from None


def _frame_score(dataset: str, name: str, frame: Frame, gt: np.ndarray) -> FrameScore:
    return FrameScore(
        dataset=dataset,
        name=name,
        areas=frame.labeling.n,
        segments=int(gt_segments(gt).max()),
        purity=labeling_purity(frame.labeling.filled, gt),
    )


def _noop(_: str) -> None:
    return None


def evaluate_sequence(
    frames: Iterable[tuple[str, np.ndarray, np.ndarray]],
    methods: Sequence[str],
    *,
    dataset: str,
    preset: str = "default",
    step: Step | None = None,
) -> tuple[tuple[FrameScore, ...], tuple[PairScore, ...]]:
    """Score methods on the consecutive pairs of a real sequence with colour ground truth.

    Parameters
    ----------
    frames : iterable of (name, image, gt)
        In sequence order; ``image`` is (H, W, 3) uint8 line art, ``gt`` the colour frame
        of the same size (pure black = line). Read lazily: at most two frames are kept.
    methods : sequence of str
    dataset : str
        Column name in the tables.
    preset : str
        Labeling preset.
    step : callable, optional
        Called with a short description after each frame analysed and each
        (pair, method) scored.

    Returns
    -------
    (frame scores, pair scores)
    """
    methods = check_methods(methods)
    step = step or _noop
    frame_scores: list[FrameScore] = []
    pair_scores: list[PairScore] = []
    prev: tuple[str, Frame, np.ndarray] | None = None
    for name, image, gt in frames:
        frame = _analyse(name, image, gt, preset)
        frame_scores.append(_frame_score(dataset, name, frame, gt))
        step(f"{dataset} {name}: {frame.labeling.n} areas")
        if prev is not None:
            pname, pframe, pgt = prev
            features = pair_of(pframe, frame)
            label = f"{_stem(pname)}-{_stem(name)}"
            for method in methods:
                pair_scores.append(
                    score_pair(pframe, frame, method, features=features, gt_a=pgt, gt_b=gt, dataset=dataset, pair=label)
                )
                step(f"{dataset} {label} {method}")
        prev = (name, frame, gt)
    return tuple(frame_scores), tuple(pair_scores)


def _stem(name: str) -> str:
    base = name.replace("\\", "/").rsplit("/", 1)[-1]
    return base.rsplit(".", 1)[0] if "." in base else base


def evaluate_cases(
    cases: Iterable,
    methods: Sequence[str],
    *,
    preset: str = "default",
    corrections: bool = True,
    step: Step | None = None,
) -> tuple[tuple[FrameScore, ...], tuple[PairScore, ...]]:
    """Score methods on synthetic cases (:class:`nakawari.synth.SynthCase`).

    The column (``dataset``) of a case is its kind; pairs are named ``"<kind>/<seed>"``.
    The part-id maps serve as the colour ground truth too (one colour per part).
    Arguments as for :func:`evaluate_sequence`.
    """
    methods = check_methods(methods)
    step = step or _noop
    frame_scores: list[FrameScore] = []
    pair_scores: list[PairScore] = []
    for case in cases:
        label = f"{case.kind}/{case.seed}"
        fa = _analyse(f"{label} A", case.a, case.parts_a, preset)
        step(f"{label} A: {fa.labeling.n} areas")
        fb = _analyse(f"{label} B", case.b, case.parts_b, preset)
        step(f"{label} B: {fb.labeling.n} areas")
        frame_scores.append(_frame_score(case.kind, f"{label} A", fa, case.parts_a))
        frame_scores.append(_frame_score(case.kind, f"{label} B", fb, case.parts_b))
        features = pair_of(fa, fb)
        for method in methods:
            pair_scores.append(
                score_pair(
                    fa,
                    fb,
                    method,
                    features=features,
                    gt_a=case.parts_a,
                    gt_b=case.parts_b,
                    parts=(case.parts_a, case.parts_b),
                    corrections=corrections,
                    dataset=case.kind,
                    pair=label,
                )
            )
            step(f"{label} {method}")
    return tuple(frame_scores), tuple(pair_scores)
