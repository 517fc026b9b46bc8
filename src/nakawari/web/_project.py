"""Opening a UI project folder and saving a session into it (through :mod:`nakawari.io`)."""

from __future__ import annotations

import json
import os
import threading
from collections.abc import Callable
from pathlib import Path

from .. import export
from .. import io as nio
from ..io import _ui as nio_ui
from ..label import PRESETS
from ..match import DEFAULT_METHOD, METHODS
from ..pipeline import analyse_frame
from ._options import preview_times
from ._session import Session

__all__ = ["EXPORT_FILES", "FolderStore", "default_project_dir", "export_inbetweens", "exported_files", "open_project"]

#: Files ``nakawari inbetween`` writes besides the frames ``inbetween_NN.png/.svg``.
EXPORT_FILES = ("inbetween.json", "strokes_a.svg", "strokes_b.svg", "animation.gif", "animation.mp4", "animation.svg")


def default_project_dir(a: str | os.PathLike[str], b: str | os.PathLike[str]) -> Path:
    """``<folder of A>/<A stem>__<B stem>.nakawari``, the default project folder.

    >>> default_project_dir("shots/c012/k1.png", "shots/c012/k2.png").as_posix()
    'shots/c012/k1__k2.nakawari'
    """
    pa, pb = Path(a), Path(b)
    return pa.parent / f"{pa.stem}__{pb.stem}.nakawari"


class FolderStore:
    """Save a :class:`Session` into its project folder.

    The folder is a ``nakawari match`` output folder plus ui_state.json. On every change
    ``correspondence.json`` (with the corrections) and ``ui_state.json`` are written at
    once, atomically, before the edit returns; when only the history position or the view
    changed, ``ui_state.json`` alone. The label maps are written on the first save only
    (they never change during a session). The pictures ``areas.png`` and ``strokes.png``
    take longest to encode, so with ``background=True`` a worker thread writes them
    just after, always for the latest state; :meth:`flush` waits for it.
    """

    def __init__(self, out_dir: str | os.PathLike[str], *, background: bool = True,
                 warn: Callable[[str], None] = lambda _m: None) -> None:
        self.out_dir = Path(out_dir)
        self.background = background
        self._warn = warn
        self._written: str | None = None  # solve key of the correspondence.json on disk
        self._labels_written = False
        self._cond = threading.Condition()
        self._pending: tuple | None = None
        self._busy = False
        self._thread: threading.Thread | None = None

    def __call__(self, session: Session) -> None:
        key = session.solve_key()
        if key == self._written and self._labels_written:
            nio_ui.write_ui_state(self.out_dir, session.ui_state())
            return
        fa, fb, result = session.fa, session.fb, session.result
        doc = nio.correspondence_document(
            frames=session.frames,
            labelings={"a": fa.labeling, "b": fb.labeling},
            strokes={"a": fa.strokes, "b": fb.strokes},
            correspondence=result,
            method=session.method,
            preset=session.preset,
        )
        labels = {} if self._labels_written else {"a": fa.labeling.labels, "b": fb.labeling.labels}
        job = (fa, fb, result)
        pictures = {} if self.background else _pictures(*job)
        nio_ui.save_ui_project(self.out_dir, document=doc, labels=labels, pictures=pictures, state=session.ui_state())
        self._labels_written, self._written = True, key
        if self.background:
            with self._cond:
                self._pending = job
                if self._thread is None:
                    self._thread = threading.Thread(target=self._work, name="nakawari-pictures", daemon=True)
                    self._thread.start()
                self._cond.notify_all()

    def _work(self) -> None:
        while True:
            with self._cond:
                while self._pending is None:
                    self._cond.wait()
                job, self._pending, self._busy = self._pending, None, True
            try:
                for name, image in _pictures(*job).items():
                    nio.write_png(self.out_dir / name, image)
            except Exception as err:  # a full disk must not kill the server; the next save retries
                self._warn(f"warning: could not write areas.png/strokes.png: {err}")
            finally:
                with self._cond:
                    self._busy = False
                    self._cond.notify_all()

    def flush(self, timeout: float = 60.0) -> None:
        """Wait until the pictures on disk show the last saved state."""
        with self._cond:
            self._cond.wait_for(lambda: self._pending is None and not self._busy, timeout=timeout)


def _pictures(fa, fb, result) -> dict:
    return {
        "areas.png": export.areas_figure(fa.labeling, fb.labeling, result.matching),
        "strokes.png": export.strokes_figure(
            fa.labeling.labels.shape, fa.strokes, fb.labeling.labels.shape, fb.strokes, result.strokes
        ),
    }


def open_project(
    a: str | os.PathLike[str] | None,
    b: str | os.PathLike[str] | None,
    out_dir: str | os.PathLike[str],
    *,
    method: str | None = None,
    preset: str | None = None,
    say: Callable[[str], None] = lambda _m: None,
    warn: Callable[[str], None] = lambda _m: None,
    background: bool = True,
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
    warn : callable
        Warnings: a changed keyframe, pictures that could not be written.
    background : bool
        Write areas.png and strokes.png from a worker thread (see :class:`FolderStore`).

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
        save=FolderStore(out, background=background, warn=warn),
    )
    for w in session.warnings:
        warn(f"warning: {w}")
    session.save_now()
    return session


def export_inbetweens(
    session: Session,
    out_dir: str | os.PathLike[str],
    *,
    count: int | None = None,
    spacing: str | None = None,
    ease: str = "none",
    interp: str | None = None,
    unmatched: str = "fade",
) -> list[str]:
    """Write what ``nakawari inbetween A B -o out_dir`` writes, from the session's frames
    and its current (corrected) correspondence, with the session's matcher and options.

    The outputs
    (``inbetween_NN.png/.svg``, ``strokes_a/b.svg``, ``animation.gif/.mp4/.svg``,
    ``inbetween.json``) show the corrected correspondence. Edits wait while it runs.

    Returns
    -------
    list of str
        The names of the files written, as listed by ``inbetween.json``.

    Raises
    ------
    InputError
        A keyframe changed on disk since the session opened it, or the command failed.
    ValueError
        Bad options (checked by :meth:`Session.preview`'s rules).
    """
    from ..export import InbetweenOptions, inbetween_outputs
    from ..inbetween import DEFAULT_INTERP, parse_spacing

    interp = interp or DEFAULT_INTERP
    times = preview_times(count=count, spacing=spacing, ease=ease, interp=interp, unmatched=unmatched)
    out = Path(out_dir)
    with session.lock:
        for side in ("a", "b"):
            path = session.frames[side]["path"]
            if not Path(path).is_file() or nio.file_sha256(path) != session.frames[side]["sha256"]:
                raise nio.InputError(f"{path}: keyframe {side.upper()} changed on disk since the UI opened it; restart nakawari ui")
        if session.fa.image.shape != session.fb.image.shape:
            raise ValueError("keyframes: inbetweens need keyframes of one size")
        session.save_now()
        options = InbetweenOptions(
            times=tuple(float(t) for t in times),
            method=session.method,
            preset=session.preset,
            interp=interp,
            ease=ease,
            spacing=parse_spacing(spacing) if spacing else None,
            unmatched=unmatched,
        )
        keys = {side: {"path": Path(session.frames[side]["path"]).resolve(), "sha256": session.frames[side]["sha256"]}
                for side in ("a", "b")}  # fmt: skip
        files, manifest, _ = inbetween_outputs(session.fa, session.fb, session.result, keys=keys, options=options)
        nio.write_inbetween_outputs(out, files, manifest)
    return exported_files(out)


def exported_files(out_dir: str | os.PathLike[str]) -> list[str]:
    """The ``nakawari inbetween`` outputs present in the folder, frames as its manifest lists them."""
    raw = nio_ui.read_project_file(out_dir, EXPORT_FILES[0])
    try:
        manifest = json.loads(raw) if raw else {}
    except (UnicodeDecodeError, json.JSONDecodeError):
        manifest = {}
    rows = manifest.get("frames", []) if isinstance(manifest, dict) else []
    frames = [n for row in rows if isinstance(row, dict) for n in (row.get("png"), row.get("svg")) if isinstance(n, str)]
    present = [n for n in frames if nio_ui.read_project_file(out_dir, n) is not None]
    return [*present, *(n for n in EXPORT_FILES if nio_ui.read_project_file(out_dir, n) is not None)]
