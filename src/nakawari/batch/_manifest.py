"""The per-pair manifest ``OUT/<a>__<b>/batch.json`` and the completeness check.

A pair is complete when its manifest exists and names the same keyframe hashes, the same
options, the same saved corrections and output files that are all still on disk with the
hashes it recorded. Anything else (no manifest, a keyframe edited, other options, a
correction saved by the UI, an output deleted or changed) makes the pair run again.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Any

from .. import io as nio
from ..io import _batch as bio

__all__ = ["MANIFEST_FORMAT", "corrections_sha256", "manifest_document", "stale_reason"]

#: Value of the ``"format"`` key of ``batch.json``.
MANIFEST_FORMAT = "nakawari.batch.pair"
_VERSION = 1


def corrections_sha256(corrections: dict[str, Any]) -> str:
    """SHA-256 of a ``corrections`` object in canonical JSON (sorted keys, no spaces).

    Examples
    --------
    >>> empty = {"forced": [], "forbidden": [], "unmatched_a": [], "unmatched_b": []}
    >>> corrections_sha256(empty) == corrections_sha256(dict(reversed(list(empty.items()))))
    True
    """
    text = json.dumps(corrections, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def manifest_document(
    *,
    pair: str,
    keys: dict[str, dict[str, str]],
    options: dict[str, Any],
    corrections: str,
    frames: list[str],
    outputs: dict[str, str],
) -> dict[str, Any]:
    """The ``batch.json`` of a finished pair (pure).

    Parameters
    ----------
    pair : str
        Folder name ``<a>__<b>``.
    keys : dict
        ``{"a": {"name": ..., "sha256": ...}, "b": {...}}``.
    options : dict
        The options document (:meth:`nakawari.batch.PairOptions.document`).
    corrections : str
        :func:`corrections_sha256` of the corrections written into correspondence.json.
    frames : list of str
        The inbetween PNGs in time order.
    outputs : dict
        Every file the pair wrote (name -> SHA-256), the manifest excepted.
    """
    return {
        "format": MANIFEST_FORMAT,
        "version": _VERSION,
        "pair": pair,
        "keys": keys,
        "options": options,
        "corrections_sha256": corrections,
        "frames": list(frames),
        "outputs": dict(sorted(outputs.items())),
    }


def stale_reason(folder: str | Path, *, key_sha: dict[str, str | None], options: dict[str, Any]) -> str | None:
    """Why the pair in ``folder`` must run, or None when its outputs are complete.

    Parameters
    ----------
    folder : path
        ``OUT/<a>__<b>``.
    key_sha : dict
        Current SHA-256 of keyframes ``"a"`` and ``"b"`` (None when unreadable).
    options : dict
        The options document of this run.

    Returns
    -------
    str or None
        ``"new"``, ``"keyframe a changed"``, ``"options changed"``, ``"corrections changed"``,
        ``"output missing: NAME"``, ``"output changed: NAME"``, ...
    """
    folder = Path(folder)
    doc = bio.read_json_or_none(folder / bio.BATCH_MANIFEST)
    if doc is None:
        return "new"
    if not isinstance(doc, dict) or doc.get("format") != MANIFEST_FORMAT or doc.get("version") != _VERSION:
        return "manifest unreadable"
    for side in ("a", "b"):
        if key_sha[side] is None or (doc.get("keys") or {}).get(side, {}).get("sha256") != key_sha[side]:
            return f"keyframe {side} changed"
    if doc.get("options") != json.loads(json.dumps(options)):
        return "options changed"
    try:
        saved, _ = nio.read_corrections(folder, sha_a=key_sha["a"] or "", sha_b=key_sha["b"] or "")
    except nio.InputError:
        return f"{nio.CORRESPONDENCE} unreadable"
    if corrections_sha256(saved) != doc.get("corrections_sha256"):
        return "corrections changed"
    outputs = doc.get("outputs")
    if not isinstance(outputs, dict) or nio.CORRESPONDENCE not in outputs:
        return "manifest unreadable"
    for name, sha in outputs.items():
        path = folder / str(name)
        if Path(name).name != name or not path.is_file():
            return f"output missing: {name}"
        if nio.file_sha256(path) != sha:
            return f"output changed: {name}"
    return None
