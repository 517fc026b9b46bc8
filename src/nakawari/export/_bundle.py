"""What ``nakawari match`` and ``nakawari inbetween`` write, built in memory.

The commands, the batch runner and the correction UI all write the same folders; these
functions build their contents (documents, arrays and encoded files) once, so there is one
way to do it. Nothing here touches the disk: :mod:`nakawari.io` writes the results.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import inbetween as ib
from ..io._images import encode_png
from ..io._project import correspondence_document
from ..pipeline import Correspondence, Frame
from ._animation import encode_gif, encode_mp4
from ._figures import areas_figure, strokes_figure
from ._svg import COORDINATES_NOTE, animated_svg, frame_svg

__all__ = ["InbetweenOptions", "inbetween_outputs", "match_outputs"]


@dataclass(frozen=True)
class InbetweenOptions:
    """Options of an inbetween run (validated by the caller's front end).

    ``times`` are the inbetweens' times in (0, 1); ``spacing`` the list the user gave, if
    any; ``on`` is 1 for ones, 2 for twos.
    """

    times: tuple[float, ...]
    method: str
    preset: str
    interp: str = ib.DEFAULT_INTERP
    ease: str = "none"
    spacing: tuple[float, ...] | None = None
    unmatched: str = "fade"
    render: str = ib.DEFAULT_RENDER
    fps: float = 24.0
    on: int = 1


def match_outputs(
    fa: Frame,
    fb: Frame,
    result: Correspondence,
    *,
    keys: dict[str, dict[str, Any]],
    method: str,
    preset: str,
) -> tuple[dict[str, Any], dict[str, np.ndarray], dict[str, np.ndarray]]:
    """The correspondence document, the label maps and the pictures of a match folder.

    ``keys[side]`` holds the keyframe's ``path`` and ``sha256``. Write the result with
    :func:`nakawari.io.write_match_outputs`.
    """
    doc = correspondence_document(
        frames=keys,
        labelings={"a": fa.labeling, "b": fb.labeling},
        strokes={"a": fa.strokes, "b": fb.strokes},
        correspondence=result,
        method=method,
        preset=preset,
    )
    labels = {"a": fa.labeling.labels, "b": fb.labeling.labels}
    pictures = {
        "areas.png": areas_figure(fa.labeling, fb.labeling, result.matching),
        "strokes.png": strokes_figure(
            fa.labeling.labels.shape, fa.strokes, fb.labeling.labels.shape, fb.strokes, result.strokes
        ),
    }
    return doc, labels, pictures


def inbetween_outputs(
    fa: Frame,
    fb: Frame,
    result: Correspondence,
    *,
    keys: dict[str, dict[str, Any]],
    options: InbetweenOptions,
) -> tuple[dict[str, bytes | str], dict[str, Any], ib.Inbetweening]:
    """Every file of an inbetween folder, encoded, with its manifest and the plan.

    Files: ``inbetween_NN.png/.svg``, ``strokes_a/b.svg``, ``animation.gif/.mp4/.svg``.
    Write them with :func:`nakawari.io.write_inbetween_outputs`.
    """
    o = options
    image_a, image_b = fa.image, fb.image
    plan = ib.plan_inbetween(fa, fb, result, interp=o.interp)
    times = list(o.times)
    drawn = ib.inbetween_frames(plan, times, unmatched=o.unmatched, render=o.render, keys=(image_a, image_b))
    key_a = ib.interpolate(plan, 0.0)
    key_b = ib.interpolate(plan, 1.0)
    ids = {tr.id: (tr.stroke_a, tr.stroke_b) for tr in plan.tracks}
    width = max(2, len(str(len(times))))
    files: dict[str, bytes | str] = {}
    rows = []
    for k, (t, (strokes, image)) in enumerate(zip(times, drawn), start=1):
        stem = f"inbetween_{k:0{width}d}"
        files[f"{stem}.png"] = encode_png(image)
        files[f"{stem}.svg"] = frame_svg(strokes, title=f"{stem} t={t:.4f}", stroke_ids=ids)
        rows.append({"png": f"{stem}.png", "svg": f"{stem}.svg", "t": round(float(t), 6)})
    files["strokes_a.svg"] = frame_svg(key_a, title="key A strokes", stroke_ids=ids)
    files["strokes_b.svg"] = frame_svg(key_b, title="key B strokes", stroke_ids=ids)
    drawings = [image_a, *[im for _, im in drawn], image_b]
    hold = 1.0 / o.fps * o.on
    files["animation.gif"] = encode_gif(drawings, durations_ms=[1000.0 * hold] * len(drawings))
    sequence = ib.exposure(len(drawings), on=o.on).tolist()
    files["animation.mp4"] = encode_mp4([drawings[i] for i in sequence], fps=o.fps)
    files["animation.svg"] = animated_svg(
        [key_a, *[s for s, _ in drawn], key_b], [hold] * len(drawings), title="nakawari inbetween"
    )
    last = len(drawings) - 1
    manifest = {
        "format": "nakawari.inbetween",
        "version": 1,
        "coordinates": "SVG paths: " + COORDINATES_NOTE,
        "keys": {side: {"path": str(keys[side]["path"]), "sha256": keys[side]["sha256"]} for side in ("a", "b")},
        "size": {"width": int(image_a.shape[1]), "height": int(image_a.shape[0])},
        "method": o.method,
        "preset": o.preset,
        "interp": o.interp,
        "ease": o.ease,
        "spacing": None if o.spacing is None else list(o.spacing),
        "unmatched_mode": o.unmatched,
        "render": o.render,
        "fps": o.fps,
        "on": o.on,
        "frames": rows,
        "sequence": ["key_a" if i == 0 else "key_b" if i == last else rows[i - 1]["png"] for i in sequence],
        "stroke_pairs": len(result.strokes.pairs),
        "proximity_pairs": [[tr.stroke_a, tr.stroke_b] for tr in plan.tracks if tr.source == "proximity"],
        "unmatched": {"a": list(plan.unmatched_a), "b": list(plan.unmatched_b)},
    }
    return files, manifest, plan
