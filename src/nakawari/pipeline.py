"""The pipeline in one place: label -> depth -> match -> strokes, for a pair of frames.

:func:`analyse_frame` does the per-frame work once; :func:`correspond` matches two
analysed frames and can be called again with new constraints, reusing the features.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from .depth import DepthOrder, estimate_depth
from .label import PRESETS, Labeling, label_areas
from .match import DEFAULT_METHOD, Constraints, FrameFeatures, Matching, PairFeatures, frame_features, match, pair_features
from .strokes import Stroke, StrokeMatching, match_strokes, trace_strokes

__all__ = ["Correspondence", "Frame", "analyse_frame", "correspond", "pair_of"]


@dataclass(frozen=True)
class Frame:
    """Everything nakawari derives from one keyframe on its own."""

    image: np.ndarray
    labeling: Labeling
    depth: DepthOrder
    features: FrameFeatures
    strokes: tuple[Stroke, ...]


@dataclass(frozen=True)
class Correspondence:
    """Area and stroke correspondence between two frames."""

    matching: Matching
    strokes: StrokeMatching
    constraints: Constraints


def analyse_frame(image: np.ndarray, *, preset: str = "default") -> Frame:
    """Label, estimate depth, detect features and trace strokes of one keyframe.

    Parameters
    ----------
    image : (H, W, 3) uint8 RGB
    preset : str
        A key of :data:`nakawari.label.PRESETS`.
    """
    if preset not in PRESETS:
        raise ValueError(f"preset: expected one of {', '.join(sorted(PRESETS))}, got {preset!r}")
    labeling = label_areas(image, params=PRESETS[preset])
    gray = cv2.cvtColor(image, cv2.COLOR_RGB2GRAY)
    return Frame(
        image=image,
        labeling=labeling,
        depth=estimate_depth(labeling),
        features=frame_features(gray, labeling),
        strokes=trace_strokes(labeling),
    )


def pair_of(a: Frame, b: Frame) -> PairFeatures:
    """The pair features of two frames (compute once, reuse when re-solving)."""
    return pair_features(a.features, a.labeling, b.features, b.labeling)


def correspond(
    a: Frame,
    b: Frame,
    *,
    method: str = DEFAULT_METHOD,
    constraints: Constraints | None = None,
    features: PairFeatures | None = None,
) -> Correspondence:
    """Match the areas of two analysed frames and derive the stroke correspondence."""
    constraints = constraints if constraints is not None else Constraints()
    features = features if features is not None else pair_of(a, b)
    m = match(
        a.labeling,
        b.labeling,
        features,
        method=method,
        depth_a=a.depth,
        depth_b=b.depth,
        constraints=constraints,
    )
    sm = match_strokes(a.strokes, b.strokes, m, a.labeling, b.labeling)
    return Correspondence(matching=m, strokes=sm, constraints=constraints)
