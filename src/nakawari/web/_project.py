"""Opening a UI project folder and saving a session into it (through :mod:`nakawari.io`)."""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path

from .. import export
from .. import io as nio
from ..io import _ui as nio_ui
from ..label import PRESETS
from ..match import DEFAULT_METHOD, METHODS
from ..pipeline import analyse_frame
from ._session import Session

__all__ = ["FolderStore", "default_project_dir", "open_project"]


def default_project_dir(a: str | os.PathLike[str], b: str | os.PathLike[str]) -> Path:
    """``<folder of A>/<A stem>__<B stem>.nakawari``, the default project folder.

    >>> default_project_dir("shots/c012/k1.png", "shots/c012/k2.png").as_posix()
    'shots/c012/k1__k2.nakawari'
    """
    pa, pb = Path(a), Path(b)
    return pa.parent / f"{pa.stem}__{pb.stem}.nakawari"


class FolderStore:
    """Save a :class:`Session` into its project folder: the ``nakawari match`` outputs
    (correspondence.json with the corrections, label maps, areas.png, strokes.png) and
    ui_state.json. The label maps are written on the first save only: they never change
    during a session."""

    def __init__(self, out_dir: str | os.PathLike[str]) -> None:
        self.out_dir = Path(out_dir)
        self._labels_written = False

    def __call__(self, session: Session) -> None:
        fa, fb, result = session.fa, session.fb, session.result
        doc = nio.correspondence_document(
            frames=session.frames,
            labelings={"a": fa.labeling, "b": fb.labeling},
            strokes={"a": fa.strokes, "b": fb.strokes},
            correspondence=result,
            method=session.method,
            preset=session.preset,
        )
        pictures = {
            "areas.png": export.areas_figure(fa.labeling, fb.labeling, result.matching),
            "strokes.png": export.strokes_figure(
                fa.labeling.labels.shape, fa.strokes, fb.labeling.labels.shape, fb.strokes, result.strokes
            ),
        }
        labels = {} if self._labels_written else {"a": fa.labeling.labels, "b": fb.labeling.labels}
        nio_ui.save_ui_project(self.out_dir, document=doc, labels=labels, pictures=pictures, state=session.ui_state())
        self._labels_written = True


def open_project(
    a: str | os.PathLike[str] | None,
    b: str | os.PathLike[str] | None,
    out_dir: str | os.PathLike[str],
    *,
    method: str | None = None,
    preset: str | None = None,
    say: Callable[[str], None] = lambda _m: None,
) -> Session:
    """Analyse the keyframes, restore the saved corrections and history, save once.

    Parameters
    ----------
    a, b : path or None
        The keyframes; None for both reopens the ones recorded in the project.
    out_dir : path
        The project folder (created if missing).
    method, preset : str, optional
        Matcher and labeling preset; by default the project's, else the defaults.
    say : callable
        Progress messages.

    Raises
    ------
    InputError
        Unreadable keyframes or project files, or no keyframes given for a new project.
    """
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise nio.InputError(f"{out}: not a folder")
    doc = nio_ui.read_project_document(out)
    state = nio_ui.read_ui_state(out)
    if (a is None) != (b is None):
        raise nio.InputError("keyframes: give both A and B, or neither to reopen a project")
    if a is None or b is None:
        if doc is None:
            raise nio.InputError(f"{out}: no {nio.CORRESPONDENCE} here; give the keyframes A and B")
        a, b = doc["frames"]["a"]["path"], doc["frames"]["b"]["path"]
    if method is None:
        saved = (state or {}).get("method") or (doc or {}).get("method")
        method = saved if saved in METHODS else DEFAULT_METHOD
    if preset is None:
        saved = (doc or {}).get("preset")
        preset = saved if saved in PRESETS else "default"
    frames, paths = {}, {"a": Path(a), "b": Path(b)}
    for side, path in paths.items():
        image = nio.read_image(path)
        say(f"frame {side}: {path} ({image.shape[1]}x{image.shape[0]})")
        try:
            frames[side] = analyse_frame(image, preset=preset)
        except ValueError as err:
            raise nio.InputError(f"{path}: {err}") from None
        say(f"frame {side}: {frames[side].labeling.n} areas, {len(frames[side].strokes)} strokes")
    info = {s: {"path": str(p.resolve()), "sha256": nio.file_sha256(p)} for s, p in paths.items()}
    session = Session(
        frames["a"],
        frames["b"],
        frames=info,
        method=method,
        preset=preset,
        corrections=doc["corrections"] if doc else None,
        saved_frames=doc["frames"] if doc else None,
        saved_state=state,
        saved_preset=doc["preset"] if doc else None,
        save=FolderStore(out),
    )
    for w in session.warnings:
        say(f"warning: {w}")
    session.save_now()
    return session
