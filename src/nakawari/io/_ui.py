"""The correction UI's project folder: ``nakawari match``'s outputs plus ``ui_state.json``.

A UI project folder is a ``nakawari match -o OUT`` folder (see ``docs/format.md``): the
corrections live in ``correspondence.json`` only, so ``nakawari match`` and ``nakawari
inbetween`` honour them. ``ui_state.json`` adds what only the UI needs: the undo/redo
history (a snapshot of the corrections after each edit), the state version and the view
settings. See ``docs/ui.md``.
"""

from __future__ import annotations

import json
import os
import re
from pathlib import Path
from typing import Any

import numpy as np

from ._atomic import write_text_atomic
from ._images import InputError
from ._project import CORRESPONDENCE, write_match_outputs

__all__ = [
    "UI_STATE",
    "UI_STATE_FORMAT",
    "parse_corrections",
    "read_project_document",
    "read_project_file",
    "read_ui_state",
    "save_ui_project",
    "write_ui_state",
]

UI_STATE = "ui_state.json"
UI_STATE_FORMAT = "nakawari.ui_state"
_KEYS = ("forced", "forbidden", "unmatched_a", "unmatched_b")
_SAFE_NAME = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_.-]{0,127}$")


def _is_id(x: object) -> bool:
    return isinstance(x, int) and not isinstance(x, bool) and x >= 0


def parse_corrections(obj: object, *, where: str) -> dict[str, list]:
    """Check a ``corrections`` object and return it with plain lists of ints.

    Parameters
    ----------
    obj : object
        Decoded JSON: ``{"forced": [[a, b], ...], "forbidden": [...], "unmatched_a": [...],
        "unmatched_b": [...]}``; a missing key means an empty list.
    where : str
        Names the source in the error message.

    Raises
    ------
    InputError
        When a key holds something other than the expected lists of non-negative ints.

    Examples
    --------
    >>> parse_corrections({"forced": [[1, 2]]}, where="x")
    {'forced': [[1, 2]], 'forbidden': [], 'unmatched_a': [], 'unmatched_b': []}
    """
    if not isinstance(obj, dict):
        raise InputError(f"{where}: corrections: expected an object, got {type(obj).__name__}")
    out: dict[str, list] = {}
    for key in _KEYS:
        items = obj.get(key, [])
        if not isinstance(items, list):
            raise InputError(f"{where}: corrections.{key}: expected a list, got {type(items).__name__}")
        if key in ("forced", "forbidden"):
            for p in items:
                if not (isinstance(p, list) and len(p) == 2 and all(_is_id(x) for x in p)):
                    raise InputError(f"{where}: corrections.{key}: expected [a, b] pairs of area ids, got {p!r}")
            out[key] = [[int(p[0]), int(p[1])] for p in items]
        else:
            for k in items:
                if not _is_id(k):
                    raise InputError(f"{where}: corrections.{key}: expected area ids, got {k!r}")
            out[key] = [int(k) for k in items]
    return out


def _read_json(path: Path) -> Any:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as err:
        raise InputError(f"{path}: not readable JSON ({err})") from None


def read_project_document(out_dir: str | os.PathLike[str]) -> dict[str, Any] | None:
    """The ``correspondence.json`` of a project folder, or None when there is none.

    Only the keys the UI reopens a project from are checked: ``frames.a/b.path`` and
    ``sha256`` (strings), ``method`` and ``preset`` (strings) and ``corrections``.
    """
    path = Path(out_dir) / CORRESPONDENCE
    if not path.is_file():
        return None
    doc = _read_json(path)
    if not isinstance(doc, dict) or doc.get("format") != "nakawari.correspondence":
        raise InputError(f"{path}: not a nakawari correspondence file")
    frames = doc.get("frames")
    for side in ("a", "b"):
        f = frames.get(side) if isinstance(frames, dict) else None
        if not (isinstance(f, dict) and isinstance(f.get("path"), str) and isinstance(f.get("sha256"), str)):
            raise InputError(f"{path}: frames.{side}: expected an object with path and sha256 strings")
    for key in ("method", "preset"):
        if not isinstance(doc.get(key), str):
            raise InputError(f"{path}: {key}: expected a string, got {doc.get(key)!r}")
    doc["corrections"] = parse_corrections(doc.get("corrections", {}), where=str(path))
    return doc


def read_ui_state(out_dir: str | os.PathLike[str]) -> dict[str, Any] | None:
    """The ``ui_state.json`` of a project folder, checked, or None when there is none.

    Returns a dict with ``version`` (int), ``position`` (int), ``history`` (list of
    ``{"action": dict, "corrections": dict}``), ``base`` (corrections), ``frames``
    (``{"a": {"sha256": str}, ...}``), ``method`` and ``preset`` (str or None) and ``view``
    (dict).
    """
    path = Path(out_dir) / UI_STATE
    if not path.is_file():
        return None
    doc = _read_json(path)
    if not isinstance(doc, dict) or doc.get("format") != UI_STATE_FORMAT:
        raise InputError(f"{path}: not a nakawari UI state file (format {UI_STATE_FORMAT!r})")
    history = doc.get("history")
    if not isinstance(history, list):
        raise InputError(f"{path}: history: expected a list")
    entries = []
    for k, e in enumerate(history):
        if not (isinstance(e, dict) and isinstance(e.get("action"), dict)):
            raise InputError(f"{path}: history[{k}]: expected an object with an action")
        entries.append({"action": e["action"], "corrections": parse_corrections(e.get("corrections"), where=f"{path}: history[{k}]")})
    position, version = doc.get("position"), doc.get("state_version")
    if not (_is_id(position) and position <= len(entries)):
        raise InputError(f"{path}: position: expected an int in 0..{len(entries)}, got {position!r}")
    if not _is_id(version):
        raise InputError(f"{path}: state_version: expected a non-negative int, got {version!r}")
    frames = doc.get("frames", {})
    shas = {}
    for side in ("a", "b"):
        f = frames.get(side, {}) if isinstance(frames, dict) else {}
        shas[side] = {"sha256": f.get("sha256") if isinstance(f, dict) and isinstance(f.get("sha256"), str) else ""}
    view = doc.get("view", {})
    return {
        "version": int(version),
        "position": int(position),
        "history": entries,
        "base": parse_corrections(doc.get("base", {}), where=f"{path}: base"),
        "frames": shas,
        "method": doc.get("method") if isinstance(doc.get("method"), str) else None,
        "preset": doc.get("preset") if isinstance(doc.get("preset"), str) else None,
        "view": view if isinstance(view, dict) else {},
    }


def _ui_state_text(state: dict[str, Any]) -> str:
    doc = {
        "format": UI_STATE_FORMAT,
        "version": 1,
        "state_version": int(state["version"]),
        "frames": state["frames"],
        "method": state["method"],
        "preset": state["preset"],
        "view": state["view"],
        "base": state["base"],
        "position": int(state["position"]),
        "history": state["history"],
    }
    return json.dumps(doc, indent=1) + "\n"


def save_ui_project(
    out_dir: str | os.PathLike[str],
    *,
    document: dict[str, Any],
    labels: dict[str, np.ndarray],
    pictures: dict[str, np.ndarray],
    state: dict[str, Any],
) -> None:
    """Write the match outputs (correspondence.json last) then ``ui_state.json``, each atomically.

    ``state`` holds ``version``, ``frames``, ``method``, ``preset``, ``view``, ``base``,
    ``position`` and ``history`` (see :func:`read_ui_state`). ``labels`` may be empty when
    the label maps on disk are already current.
    """
    text = _ui_state_text(state)  # fail before writing anything if it does not serialise
    write_match_outputs(out_dir, document, labels, pictures)
    write_text_atomic(Path(out_dir) / UI_STATE, text)


def write_ui_state(out_dir: str | os.PathLike[str], state: dict[str, Any]) -> None:
    """Write ``ui_state.json`` alone, atomically (when only the history or view changed)."""
    write_text_atomic(Path(out_dir) / UI_STATE, _ui_state_text(state))


def read_project_file(out_dir: str | os.PathLike[str], name: str) -> bytes | None:
    """The bytes of the file ``name`` directly inside the project folder, or None.

    ``name`` must be a plain file name (letters, digits, ``_ . -``, not starting with a dot);
    anything else, or a missing file, gives None. Callers should only pass names they
    chose themselves.
    """
    if not _SAFE_NAME.match(name) or ".." in name:
        return None
    path = Path(out_dir) / name
    try:
        if path.is_symlink() or not path.is_file():
            return None
        return path.read_bytes()
    except OSError:
        return None
