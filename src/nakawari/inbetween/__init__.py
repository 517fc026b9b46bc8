"""Stage 5: inbetween frames from the stroke correspondence.

:func:`plan_inbetween` turns an analysed key pair and its correspondence into stroke
*tracks* (corresponding vertices, the areas' motions, and where the keys' optical flow
refines them); :func:`interpolate` places the strokes at any time t; :func:`warp_frame`
(the default renderer) moves the keys' own pixels along them, or :func:`render_frame` draws
them anew. :func:`frame_times` and :func:`exposure` are the timing; :func:`inbetween_frames`
does it all for a list of times.

Coordinates are (row, col) throughout.
"""

from __future__ import annotations

import numpy as np

from ._interp import INTERPS, UNMATCHED, Inbetweening, StrokeFrame, Track, interpolate, plan_inbetween
from ._motion import AreaMotions, interpolate_similarity
from ._render import render_frame
from ._timing import EASES, ease, exposure, frame_times, parse_spacing
from ._vertex import align_pair, resample
from ._warp import warp_frame

__all__ = sorted(
    [
        "DEFAULT_INTERP",
        "DEFAULT_RENDER",
        "EASES",
        "INTERPS",
        "RENDERS",
        "UNMATCHED",
        "AreaMotions",
        "Inbetweening",
        "StrokeFrame",
        "Track",
        "align_pair",
        "ease",
        "exposure",
        "frame_times",
        "inbetween_frames",
        "interpolate",
        "interpolate_similarity",
        "parse_spacing",
        "plan_inbetween",
        "render_frame",
        "resample",
        "warp_frame",
    ]
)

#: The interpolation used when none is named.
DEFAULT_INTERP = INTERPS[0]


#: Raster renderers of :func:`inbetween_frames`.
RENDERS: tuple[str, ...] = ("strokes", "warp")
#: The renderer used when none is named: the keys' own pixels, moved along the tracks.
DEFAULT_RENDER = "warp"


def inbetween_frames(
    plan: Inbetweening,
    times: np.ndarray | list[float],
    *,
    unmatched: str = "fade",
    render: str = DEFAULT_RENDER,
    keys: tuple[np.ndarray, np.ndarray] | None = None,
) -> tuple[tuple[StrokeFrame, np.ndarray], ...]:
    """Strokes and raster image of the inbetween at each time.

    Parameters
    ----------
    plan : Inbetweening
        From :func:`plan_inbetween`.
    times : sequence of float
        Times in [0, 1], e.g. from :func:`frame_times`.
    unmatched : str
        One of :data:`UNMATCHED`.
    render : str
        One of :data:`RENDERS`: ``"warp"`` (the default) moves the keys' own pixels along the
        tracks (:func:`warp_frame`), keeping their exact lines, texture and marks the tracer
        left out; ``"strokes"`` draws the strokes anew (:func:`render_frame`), clean lines
        of the traced widths.
    keys : (image_a, image_b), optional
        The keys (RGB uint8) for ``render="warp"``; by default the plan's own.

    Returns
    -------
    tuple of (StrokeFrame, (H, W, 3) uint8)
    """
    if render not in RENDERS:
        raise ValueError(f"render: expected one of {', '.join(RENDERS)}, got {render!r}")
    if render == "warp" and keys is None and plan.keys is None:
        raise ValueError("keys: expected the two key images for render='warp' (the plan has none), got None")
    keys = keys if keys is not None else plan.keys
    out = []
    for t in np.asarray(times, np.float64).tolist():
        frame = interpolate(plan, t, unmatched=unmatched)
        image = render_frame(frame) if render == "strokes" else warp_frame(plan, t, *keys, unmatched=unmatched)
        out.append((frame, image))
    return tuple(out)
