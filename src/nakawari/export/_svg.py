"""Vector exports: one ``<path>`` per stroke, static or animated (SMIL).

Coordinates: ``x = col``, ``y = row`` in pixels of the keyframes, origin at the centre of
the top-left pixel. The ``viewBox`` starts at (-0.5, -0.5) so the drawing lies exactly on
the raster when both are opened at the same size. Every file says so in a comment and in
its ``data-coordinates`` attribute.

Each path's ``id`` is its track id (``s<A stroke id>``, or ``b<B stroke id>`` for a stroke
of B alone), so corresponding strokes carry the same id in every file. A path also carries
``data-a`` / ``data-b`` (stroke ids in A and B, where it has them) and ``data-widths`` (the
line width at each vertex; ``stroke-width`` is their median, as SVG strokes have one width).
Matched strokes have the same number of vertices in ``strokes_a.svg`` and ``strokes_b.svg``,
vertex i corresponding to vertex i.
"""

from __future__ import annotations

from collections.abc import Sequence
from xml.sax.saxutils import quoteattr

import numpy as np

__all__ = ["COORDINATES_NOTE", "animated_svg", "frame_svg"]

COORDINATES_NOTE = (
    "coordinates: x = col, y = row, in pixels of the keyframes, origin at the centre of the "
    "top-left pixel (the viewBox starts at -0.5 so the paths lie on the raster)"
)


def _num(x: float) -> str:
    s = f"{x:.2f}".rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def _d(points: np.ndarray) -> str:
    xy = [f"{_num(c)},{_num(r)}" for r, c in np.asarray(points, np.float64).tolist()]
    if len(xy) == 1:
        xy.append(xy[0])
    return "M" + xy[0] + " L" + " ".join(xy[1:])


def _hex(colour) -> str:
    r, g, b = (int(v) for v in colour)
    return f"#{r:02x}{g:02x}{b:02x}"


def _header(shape: tuple[int, int], title: str | None) -> list[str]:
    h, w = shape
    out = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="-0.5 -0.5 {w} {h}" '
        f'data-coordinates="x=col y=row">',
        f"<!-- {COORDINATES_NOTE} -->",
    ]
    if title:
        out.append(f"<title>{title.replace('&', '&amp;').replace('<', '&lt;')}</title>")
    out.append(f'<rect x="-0.5" y="-0.5" width="{w}" height="{h}" fill="#ffffff"/>')
    out.append('<g fill="none" stroke-linecap="round" stroke-linejoin="round">')
    return out


def frame_svg(frame, *, title: str | None = None, stroke_ids: dict[str, tuple[int, int]] | None = None) -> str:
    """One frame's strokes as an SVG document.

    Parameters
    ----------
    frame : nakawari.inbetween.StrokeFrame
        The strokes (points (row, col), widths, colours, opacity).
    title : str, optional
        ``<title>`` of the document.
    stroke_ids : dict, optional
        Track id -> (A stroke id, B stroke id) (0 = none), written as ``data-a``/``data-b``.

    Examples
    --------
    >>> from nakawari.inbetween import StrokeFrame
    >>> f = StrokeFrame(0.5, (10, 20), ("s3",), (np.array([[1.0, 2.0], [3.0, 4.5]]),),
    ...                 (np.array([2.0, 2.0]),), np.zeros((1, 3), np.uint8), np.ones(1))
    >>> [line for line in frame_svg(f).splitlines() if "<path" in line][0][:38]
    '<path id="s3" d="M2,1 L4.5,3" stroke="'
    """
    lines = _header(frame.shape, title)
    for k, tid in enumerate(frame.ids):
        widths = np.asarray(frame.widths[k], np.float64)
        extra: dict[str, str] = {}
        if stroke_ids and tid in stroke_ids:
            a, b = stroke_ids[tid]
            if a:
                extra["data-a"] = str(a)
            if b:
                extra["data-b"] = str(b)
        extra["data-widths"] = " ".join(_num(w) for w in widths.tolist())
        op = float(frame.opacity[k])
        opacity = "" if op >= 1.0 else f' stroke-opacity="{_num(op)}"'
        lines.append(
            f'<path id={quoteattr(tid)} d="{_d(frame.points[k])}" stroke="{_hex(frame.colours[k])}" '
            f'stroke-width="{_num(float(np.median(widths)))}"{opacity} '
            + " ".join(f"{key}={quoteattr(v)}" for key, v in extra.items())
            + "/>"
        )
    lines += ["</g>", "</svg>"]
    return "\n".join(lines) + "\n"


def animated_svg(frames: Sequence, durations_s: Sequence[float], *, title: str | None = None, loop: bool = True) -> str:
    """Frames as one SVG animated with SMIL ``<animate>`` (plays in a web browser).

    Each track is one ``<path>``; its ``d`` (and, where they change, ``stroke-opacity``,
    ``stroke-width`` and ``stroke``) step through the frames with ``calcMode="discrete"``,
    so every drawing is shown for its own duration, as on ones or twos. A track missing
    from a frame (zero opacity) keeps its nearest shape there, invisible.

    Parameters
    ----------
    frames : sequence of StrokeFrame
        In order (keys included), all of one size.
    durations_s : sequence of float
        How long each frame is shown, in seconds.
    title : str, optional
    loop : bool
        Repeat forever, else play once and stop on the last frame.
    """
    if len(frames) == 0:
        raise ValueError("frames: expected at least one frame, got none")
    if len(durations_s) != len(frames):
        raise ValueError(f"durations_s: expected {len(frames)} durations, got {len(durations_s)}")
    total = float(sum(durations_s))
    if not total > 0:
        raise ValueError(f"durations_s: expected positive durations, got {list(durations_s)!r}")
    starts = np.concatenate([[0.0], np.cumsum(durations_s)[:-1]]) / total
    key_times = ";".join(f"{v:.6f}".rstrip("0").rstrip(".") or "0" for v in starts.tolist())
    order: list[str] = []
    seen: set[str] = set()
    where: dict[str, dict[int, int]] = {}
    for f_index, f in enumerate(frames):
        for k, tid in enumerate(f.ids):
            if tid not in seen:
                seen.add(tid)
                order.append(tid)
            where.setdefault(tid, {})[f_index] = k
    repeat = "indefinite" if loop else "1"
    lines = _header(frames[0].shape, title)
    n = len(frames)
    for tid in order:
        present = where[tid]
        idx = sorted(present)
        ds, ops, ws, cs = [], [], [], []
        for f_index in range(n):
            near = min(idx, key=lambda i: (abs(i - f_index), i))
            f, k = frames[near], present[near]
            ds.append(_d(f.points[k]))
            ops.append(_num(float(f.opacity[k])) if f_index in present else "0")
            ws.append(_num(float(np.median(f.widths[k]))))
            cs.append(_hex(f.colours[k]))
        anim = []
        for attr, values in (("d", ds), ("stroke-opacity", ops), ("stroke-width", ws), ("stroke", cs)):
            if attr == "d" or len(set(values)) > 1:
                anim.append(
                    f'<animate attributeName="{attr}" values="{";".join(values)}" keyTimes="{key_times}" '
                    f'dur="{_num(total)}s" calcMode="discrete" repeatCount="{repeat}" fill="freeze"/>'
                )
        lines.append(
            f'<path id={quoteattr(tid)} d="{ds[0]}" stroke="{cs[0]}" stroke-width="{ws[0]}" stroke-opacity="{ops[0]}">'
        )
        lines += anim
        lines.append("</path>")
    lines += ["</g>", "</svg>"]
    return "\n".join(lines) + "\n"
