"""Writing and reading :class:`nakawari.synth.SynthCase` folders.

A case folder holds ``a.png``, ``b.png``, ``middle.png`` (8-bit RGB),
``parts_a.png``, ``parts_b.png``, ``parts_middle.png`` (16-bit greyscale, value = part
id, 0 = line) and ``truth.json`` with the rest of the ground truth.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
from PIL import Image

from ..synth import SynthCase
from ._atomic import write_bytes_atomic, write_text_atomic
from ._images import InputError, encode_png, read_image

__all__ = ["TRUTH_FORMAT", "read_case", "write_case"]

#: Value of the ``"format"`` key of ``truth.json``.
TRUTH_FORMAT = "nakawari-synth-case"
_VERSION = 1
_IMAGES = ("a", "b", "middle")
_PARTS = ("parts_a", "parts_b", "parts_middle")


def write_case(case: SynthCase, directory: str | os.PathLike[str]) -> None:
    """Write ``case`` into ``directory`` (created if missing), every file atomically.

    Parameters
    ----------
    case : SynthCase
    directory : path-like

    Notes
    -----
    ``truth.json`` holds ``format``, ``version``, ``kind``, ``seed``, ``degradations``,
    ``size`` (``[height, width]``), ``coordinates`` (``"row-col"``), ``line_width``,
    ``stroke_gap``, ``part_names``, ``stroke_truth`` (``[[p, q], ...]``),
    ``transforms_ab`` (``{"id": [[a, b, c], [d, e, f]]}``, taking ``(row, col, 1)`` in A
    to B), ``depth_order_a``, ``depth_order_b`` (ids back to front) and ``files``.
    """
    if not isinstance(case, SynthCase):
        raise ValueError(f"case: expected a SynthCase, got {type(case).__name__}")
    if len(case.part_names) > 65536:
        raise ValueError(f"case: expected at most 65535 part ids, got {len(case.part_names) - 1}")
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    for name in _IMAGES:
        write_bytes_atomic(out / f"{name}.png", encode_png(getattr(case, name)))
    for name in _PARTS:
        write_bytes_atomic(out / f"{name}.png", encode_png(getattr(case, name).astype(np.uint16)))
    truth = {
        "format": TRUTH_FORMAT,
        "version": _VERSION,
        "kind": case.kind,
        "seed": case.seed,
        "degradations": list(case.degradations),
        "size": list(case.size),
        "coordinates": "row-col",
        "line_width": case.line_width,
        "stroke_gap": case.stroke_gap,
        "part_names": list(case.part_names),
        "stroke_truth": [list(p) for p in case.stroke_truth],
        "transforms_ab": {
            str(k): np.asarray(v, dtype=np.float64).tolist() for k, v in sorted(case.transforms_ab.items())
        },
        "depth_order_a": list(case.depth_order_a),
        "depth_order_b": list(case.depth_order_b),
        "files": {n: f"{n}.png" for n in (*_IMAGES, *_PARTS)},
    }
    write_text_atomic(out / "truth.json", json.dumps(truth, indent=1) + "\n")


def _read_parts(path: Path) -> np.ndarray:
    if not path.is_file():
        raise InputError(f"{path}: no such file")
    try:
        with Image.open(path) as im:
            im.load()
            a = np.asarray(im)
    except (OSError, ValueError, SyntaxError) as err:
        raise InputError(f"{path}: not a readable image ({err.__class__.__name__}: {err})") from None
    if a.ndim != 2:
        raise InputError(f"{path}: expected a single-channel part-id image, got shape {a.shape}")
    return a.astype(np.int32)


def read_case(directory: str | os.PathLike[str]) -> SynthCase:
    """Read a folder written by :func:`write_case` back into a :class:`SynthCase`.

    Raises
    ------
    InputError
        If a file is missing or unreadable, or ``truth.json`` is not a case description.
    """
    src = Path(directory)
    tpath = src / "truth.json"
    if not tpath.is_file():
        raise InputError(f"{tpath}: no such file")
    try:
        t = json.loads(tpath.read_text(encoding="utf-8"))
        if t.get("format") != TRUTH_FORMAT:
            raise InputError(f"{tpath}: not a nakawari synth case (format {t.get('format')!r})")
        size = (int(t["size"][0]), int(t["size"][1]))
        arrays = {n: read_image(src / f"{n}.png") for n in _IMAGES}
        arrays.update({n: _read_parts(src / f"{n}.png") for n in _PARTS})
        for n, arr in arrays.items():
            if arr.shape[:2] != size:
                raise InputError(f"{src / (n + '.png')}: expected {size[0]}x{size[1]}, got {arr.shape[:2]}")
            arr.setflags(write=False)
        transforms = {}
        for k, v in t["transforms_ab"].items():
            m = np.asarray(v, dtype=np.float64)
            m.setflags(write=False)
            transforms[int(k)] = m
        return SynthCase(
            **arrays,
            part_names=tuple(str(n) for n in t["part_names"]),
            stroke_truth=tuple((int(p), int(q)) for p, q in t["stroke_truth"]),
            transforms_ab=transforms,
            depth_order_a=tuple(int(i) for i in t["depth_order_a"]),
            depth_order_b=tuple(int(i) for i in t["depth_order_b"]),
            kind=str(t["kind"]),
            seed=int(t["seed"]),
            degradations=tuple(str(d) for d in t["degradations"]),
            size=size,
            line_width=float(t["line_width"]),
            stroke_gap=float(t["stroke_gap"]),
        )
    except (KeyError, TypeError, ValueError, IndexError) as err:
        if isinstance(err, InputError):
            raise
        raise InputError(f"{tpath}: malformed case description ({err.__class__.__name__}: {err})") from None
