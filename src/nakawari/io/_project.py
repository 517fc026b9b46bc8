"""The ``match`` output folder: correspondence.json, label maps and pictures.

The format is documented in ``docs/format.md`` and checked by
``nakawari/correspondence.schema.json``.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from ._atomic import write_bytes_atomic, write_text_atomic
from ._images import InputError, encode_png

__all__ = [
    "CORRESPONDENCE",
    "FORMAT_VERSION",
    "correspondence_document",
    "file_sha256",
    "read_corrections",
    "write_match_outputs",
]

CORRESPONDENCE = "correspondence.json"
FORMAT_VERSION = 1
COORDINATES = "row-col: points are [row, col] in pixels, row down, col right, origin at the centre of the top-left pixel"


def file_sha256(path: str | os.PathLike[str]) -> str:
    """Hex SHA-256 of a file's bytes."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def _r(x: float, nd: int = 2) -> float:
    return float(round(float(x), nd))


def correspondence_document(
    *,
    frames: dict[str, dict[str, Any]],
    labelings: dict[str, Any],
    strokes: dict[str, Any],
    correspondence: Any,
    method: str,
    preset: str,
) -> dict[str, Any]:
    """Build the JSON document of a correspondence (pure; no I/O).

    ``frames[side]`` holds ``path``, ``sha256``; ``labelings``/``strokes`` map "a"/"b" to a
    :class:`~nakawari.label.Labeling` / tuple of :class:`~nakawari.strokes.Stroke`.
    """
    m = correspondence.matching
    doc: dict[str, Any] = {
        "format": "nakawari.correspondence",
        "version": FORMAT_VERSION,
        "coordinates": COORDINATES,
        "method": method,
        "preset": preset,
        "frames": {},
        "regions": {},
        "region_matches": [],
        "unmatched": {},
        "strokes": {},
        "stroke_matches": [],
        "corrections": {
            "forced": [list(p) for p in correspondence.constraints.forced],
            "forbidden": [list(p) for p in correspondence.constraints.forbidden],
            "unmatched_a": list(correspondence.constraints.unmatched_a),
            "unmatched_b": list(correspondence.constraints.unmatched_b),
        },
    }
    for side in ("a", "b"):
        lab = labelings[side]
        h, w = lab.labels.shape
        doc["frames"][side] = {
            "path": str(frames[side]["path"]),
            "sha256": frames[side]["sha256"],
            "width": int(w),
            "height": int(h),
            "labels": f"labels_{side}.png",
            "line_width": _r(lab.line_width),
        }
        doc["regions"][side] = [
            {
                "id": r.id,
                "area": r.area,
                "centroid": [_r(r.centroid[0]), _r(r.centroid[1])],
                "bbox": list(r.bbox),
                "color": [_r(c, 1) for c in r.color],
                "is_background": r.is_background,
            }
            for r in lab.regions
        ]
        doc["strokes"][side] = [
            {
                "id": s.id,
                "regions": [int(s.regions[0]), int(s.regions[1])],
                "points": [[_r(p[0]), _r(p[1])] for p in s.points.tolist()],
                "widths": [_r(x) for x in s.widths.tolist()],
            }
            for s in strokes[side]
        ]
    for (a, b), s, u in zip(m.pairs.tolist(), m.scores.tolist(), m.user.tolist()):
        doc["region_matches"].append({"a": a, "b": b, "score": _r(s, 4), "source": "user" if u else "auto"})
    matched_a = set(m.pairs[:, 0].tolist())
    matched_b = set(m.pairs[:, 1].tolist())
    doc["unmatched"]["a"] = [k for k in range(1, m.n_a + 1) if k not in matched_a]
    doc["unmatched"]["b"] = [k for k in range(1, m.n_b + 1) if k not in matched_b]
    sm = correspondence.strokes
    for (a, b), s in zip(sm.pairs.tolist(), sm.scores.tolist()):
        doc["stroke_matches"].append({"a": a, "b": b, "score": _r(s, 4)})
    return doc


def write_match_outputs(
    out_dir: str | os.PathLike[str],
    document: dict[str, Any],
    labels: dict[str, np.ndarray],
    pictures: dict[str, np.ndarray],
) -> None:
    """Write correspondence.json, labels_a/b.png (uint16) and the pictures, each atomically.

    All PNGs are encoded before anything is written; the JSON goes last, so a folder with a
    correspondence.json always has the label maps it names.
    """
    out = Path(out_dir)
    for side, lab in labels.items():
        if lab.max() > 65535:
            raise InputError(f"{out}: frame {side} has {int(lab.max())} areas, above the 65535 a 16-bit label map holds")
    blobs = {f"labels_{side}.png": encode_png(lab.astype(np.uint16)) for side, lab in labels.items()}
    blobs.update({name: encode_png(img) for name, img in pictures.items()})
    text = json.dumps(document, indent=1, sort_keys=False) + "\n"
    out.mkdir(parents=True, exist_ok=True)
    for name, data in blobs.items():
        write_bytes_atomic(out / name, data)
    write_text_atomic(out / CORRESPONDENCE, text)


def read_corrections(out_dir: str | os.PathLike[str], *, sha_a: str, sha_b: str) -> tuple[dict[str, Any], list[str]]:
    """Read the user corrections saved in ``out_dir/correspondence.json``, if any.

    Returns the corrections dict (empty lists when there is no file) and a list of warnings,
    e.g. when a keyframe changed since the corrections were made. Corrections are kept even
    then; the matcher drops those that refer to areas that no longer exist.
    """
    path = Path(out_dir) / CORRESPONDENCE
    empty: dict[str, Any] = {"forced": [], "forbidden": [], "unmatched_a": [], "unmatched_b": []}
    if not path.is_file():
        return empty, []
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as err:
        raise InputError(f"{path}: not a valid correspondence file ({err})") from None
    corr = doc.get("corrections", {}) if isinstance(doc, dict) else None
    if not isinstance(corr, dict):
        raise InputError(f"{path}: corrections: expected an object, got {type(corr).__name__}")

    def is_id(x: Any) -> bool:
        return isinstance(x, int) and not isinstance(x, bool) and x >= 1

    result: dict[str, Any] = {}
    for key in empty:
        items = corr.get(key, [])
        pairs = key in ("forced", "forbidden")
        if not isinstance(items, list) or not all(
            (isinstance(x, list) and len(x) == 2 and all(is_id(v) for v in x)) if pairs else is_id(x)
            for x in items
        ):
            what = "a list of [a, b] pairs of area ids" if pairs else "a list of area ids"
            raise InputError(f"{path}: corrections.{key}: expected {what}, got {json.dumps(items)[:80]}")
        result[key] = [list(x) for x in items] if pairs else list(items)
    warnings = []
    for side, sha in (("a", sha_a), ("b", sha_b)):
        old = doc.get("frames", {}).get(side, {}).get("sha256")
        if old and old != sha:
            warnings.append(f"{path}: keyframe {side} changed since the corrections were saved; keeping those that still apply")
    return result, warnings
