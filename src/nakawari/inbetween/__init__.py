"""Stage 5: inbetween frames from the stroke correspondence.

:func:`plan_inbetween` turns an analysed key pair and its correspondence into stroke
*tracks* (corresponding vertices, the areas' motions); :func:`interpolate` places the
strokes at any time t; :func:`render_frame` draws them. :func:`frame_times` and
:func:`exposure` are the timing; :func:`inbetween_frames` does it all for a list of times.

Coordinates are (row, col) throughout.
"""

from __future__ import annotations

import numpy as np

from ._interp import INTERPS, UNMATCHED, Inbetweening, StrokeFrame, Track, interpolate, plan_inbetween
from ._motion import AreaMotions, interpolate_similarity
from ._render import render_frame
from ._timing import EASES, ease, exposure, frame_times, parse_spacing
from ._vertex import align_pair, resample

__all__ = sorted(
    [
        "DEFAULT_INTERP",
        "EASES",
        "INTERPS",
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
    ]
)

#: The interpolation used when none is named.
DEFAULT_INTERP = INTERPS[0]


def inbetween_frames(
    plan: Inbetweening, times: np.ndarray | list[float], *, unmatched: str = "fade"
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

    Returns
    -------
    tuple of (StrokeFrame, (H, W, 3) uint8)
    """
    out = []
    for t in np.asarray(times, np.float64).tolist():
        frame = interpolate(plan, t, unmatched=unmatched)
        out.append((frame, render_frame(frame)))
    return tuple(out)
