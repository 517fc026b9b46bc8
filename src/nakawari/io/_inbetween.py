"""The ``inbetween`` output folder: frames, SVGs, animations and ``inbetween.json``.

``nakawari inbetween A B -o OUT`` writes, each file atomically:

* ``inbetween_01.png`` ... ``inbetween_NN.png``: the inbetweens (RGB, the keys' size);
* ``inbetween_NN.svg``: the same frames as vector strokes, one ``<path>`` per stroke;
* ``strokes_a.svg``, ``strokes_b.svg``: the keys as vector strokes (matched strokes share
  their ``id`` and their number of vertices);
* ``animation.gif``, ``animation.mp4``, ``animation.svg``: key A, the inbetweens, key B
  (the GIF and MP4 show the keys' own images; the SVG their traced strokes);
* ``inbetween.json`` (last): ``format`` ("nakawari.inbetween"), ``version``,
  ``coordinates``, ``keys`` (path, sha256), ``size``, the options (``method``, ``preset``,
  ``interp``, ``ease``, ``spacing``, ``unmatched_mode``, ``render``, ``fps``, ``on``),
  ``frames`` (``png``, ``svg``, ``t`` of each inbetween), ``sequence`` (the drawing shown
  at each video frame), ``stroke_pairs`` (pairs from the correspondence),
  ``proximity_pairs`` ([A id, B id] of leftover strokes paired by the inbetweener) and
  ``unmatched`` (``a``, ``b``: stroke ids with no partner).

SVG coordinates are x = col, y = row (said in each file).
"""

from __future__ import annotations

import json
import os
import re
from pathlib import Path
from typing import Any

from ._atomic import write_bytes_atomic, write_text_atomic

__all__ = ["INBETWEEN_MANIFEST", "write_inbetween_outputs"]

INBETWEEN_MANIFEST = "inbetween.json"
_FRAME_FILE = re.compile(r"^inbetween_\d+\.(png|svg)$")


def write_inbetween_outputs(out_dir: str | os.PathLike[str], files: dict[str, bytes | str], manifest: dict[str, Any]) -> None:
    """Write every output file atomically, then the manifest ``inbetween.json``.

    Everything is encoded by the caller before this is called, so bad input never leaves
    partial output. Frame files ``inbetween_NN.png/svg`` left by an earlier run with more
    frames are removed, so the folder always matches its manifest.

    Parameters
    ----------
    out_dir : path
        Output folder (created if missing).
    files : dict
        File name -> bytes (binary) or str (UTF-8 text).
    manifest : dict
        JSON-serialisable description of the run, written last.
    """
    out = Path(out_dir)
    for name in files:
        if Path(name).name != name or name == INBETWEEN_MANIFEST:
            raise ValueError(f"files: expected plain file names other than {INBETWEEN_MANIFEST}, got {name!r}")
    text = json.dumps(manifest, indent=1) + "\n"
    out.mkdir(parents=True, exist_ok=True)
    for name, data in files.items():
        if isinstance(data, str):
            write_text_atomic(out / name, data)
        else:
            write_bytes_atomic(out / name, data)
    for old in sorted(out.iterdir()):
        if _FRAME_FILE.match(old.name) and old.name not in files:
            old.unlink()
    write_text_atomic(out / INBETWEEN_MANIFEST, text)
