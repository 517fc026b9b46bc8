"""Evaluation: the paper's accuracy measures, a naive baseline and a runner.

Metrics are pure functions on label maps, ground-truth maps and matchings (formulas in
``docs/evaluation.md``):

* :func:`labeling_purity` -- how well the closed areas follow the ground truth;
* :func:`colour_transfer_accuracy` -- segment accuracy by carrying gt colours along the
  matching, both directions (real data);
* :func:`area_match`, :func:`line_match` -- the paper's AreaMatch and LineMatch on
  synthetic cases, whose part-id maps give the exact truth (:func:`area_truth`);
* :func:`corrections_to_complete` -- a simulated user correcting the largest wrong area
  until every area is right (synthetic cases).

:func:`overlap_match` is the naive baseline ``"overlap"``; :func:`evaluate_sequence` and
:func:`evaluate_cases` run methods over real sequences and synthetic cases, and
:func:`format_tables` prints the paper's tables.
"""

from ._baseline import OVERLAP, overlap_match, overlap_solver
from ._corrections import CorrectionRun, corrections_to_complete
from ._metrics import (
    AreaMatchScore,
    AreaTruth,
    ColourTransfer,
    LineMatchScore,
    area_correct,
    area_match,
    area_truth,
    colour_transfer_accuracy,
    gt_codes,
    gt_segments,
    labeling_purity,
    line_match,
)
from ._runner import (
    FrameScore,
    PairScore,
    check_methods,
    evaluate_cases,
    evaluate_sequence,
    method_names,
    score_pair,
    solver,
)
from ._tables import format_tables, results_document, summarise

__all__ = sorted(
    [
        "AreaMatchScore",
        "AreaTruth",
        "ColourTransfer",
        "CorrectionRun",
        "FrameScore",
        "LineMatchScore",
        "OVERLAP",
        "PairScore",
        "area_correct",
        "area_match",
        "area_truth",
        "check_methods",
        "colour_transfer_accuracy",
        "corrections_to_complete",
        "evaluate_cases",
        "evaluate_sequence",
        "format_tables",
        "gt_codes",
        "gt_segments",
        "labeling_purity",
        "line_match",
        "method_names",
        "overlap_match",
        "overlap_solver",
        "results_document",
        "score_pair",
        "solver",
        "summarise",
    ]
)
