"""``OUT/sequence/``: every keyframe and inbetween of the batch in frame order, and the movie.

The sequence follows the pairs: key A of the first pair, its inbetweens, its key B, then
for every further pair its key A (unless it is the previous pair's key B), inbetweens
and key B. A frame that cannot be shown (a failed pair's inbetweens, an unreadable key)
holds the frame before it (or the first good frame, at the start), so frame numbers and
timing never depend on which pairs failed. ``OUT/sequence.json`` lists the source of every
frame; a rerun rewrites only the frames whose source changed, and encodes
``OUT/sequence.mp4`` again only when the listing changed.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .. import io as nio
from ..io import _batch as bio
from ._plan import Pair

__all__ = ["SEQUENCE_FORMAT", "Slot", "sequence_slots", "write_sequence"]

#: Value of the ``"format"`` key of ``sequence.json``.
SEQUENCE_FORMAT = "nakawari.batch.sequence"
_VERSION = 1


@dataclass(frozen=True)
class Slot:
    """One frame of the sequence: a keyframe (``pair`` empty) or a pair's inbetween ``index``."""

    key: str = ""
    pair: str = ""
    index: int = 0


def sequence_slots(pairs: Sequence[Pair], n_inbetweens: int) -> tuple[Slot, ...]:
    """The frames of the sequence in order.

    Examples
    --------
    >>> s = sequence_slots([Pair("k1.png", "k2.png"), Pair("k2.png", "k3.png")], 1)
    >>> [x.key or f"{x.pair}/{x.index}" for x in s]
    ['k1.png', 'k1__k2/1', 'k2.png', 'k2__k3/1', 'k3.png']
    """
    slots: list[Slot] = []
    previous = None
    for p in pairs:
        if p.a != previous:
            slots.append(Slot(key=p.a))
        slots.extend(Slot(pair=p.name, index=k) for k in range(1, n_inbetweens + 1))
        slots.append(Slot(key=p.b))
        previous = p.b
    return tuple(slots)


@dataclass(frozen=True)
class _Source:
    kind: str  # "key" or "inbetween"
    name: str  # KEYS_DIR-relative key name or OUT-relative inbetween path
    path: Path | None  # None: missing
    sha256: str | None
    missing: str | None = None


def _sources(
    slots: Sequence[Slot],
    keys_dir: Path,
    out: Path,
    key_sha: dict[str, str | None],
    finished: dict[str, dict[str, Any]],
) -> list[_Source]:
    found = []
    for s in slots:
        if not s.pair:
            sha = key_sha.get(s.key)
            found.append(_Source("key", s.key, keys_dir / s.key if sha else None, sha, None if sha else "keyframe unreadable"))
            continue
        manifest = finished.get(s.pair)
        if manifest is None:
            found.append(_Source("inbetween", f"{s.pair}/#{s.index}", None, None, f"pair {s.pair} failed"))
            continue
        frame = manifest["frames"][s.index - 1]
        found.append(_Source("inbetween", f"{s.pair}/{frame}", out / s.pair / frame, manifest["outputs"][frame]))
    return found


def _frames_for_movie(folder: Path, names: Sequence[str]) -> Iterator[np.ndarray]:
    for name in names:
        yield nio.read_image(folder / name)


def write_sequence(
    out: str | Path,
    *,
    keys_dir: str | Path,
    slots: Sequence[Slot],
    key_sha: dict[str, str | None],
    finished: dict[str, dict[str, Any]],
    fps: float,
    on: int,
    on_frame: Callable[[int, int], None] | None = None,
) -> dict[str, Any] | None:
    """Write ``OUT/sequence/NNNN.png``, ``OUT/sequence.mp4`` and ``OUT/sequence.json``.

    Parameters
    ----------
    out, keys_dir : path
        The batch's output folder and KEYS_DIR.
    slots : sequence of Slot
        From :func:`sequence_slots`.
    key_sha : dict
        SHA-256 of each keyframe file (None: unreadable).
    finished : dict
        Pair name -> manifest (``batch.json``) of every complete pair.
    fps, on : float, int
        Frame rate and exposure (1: ones, 2: twos) of the movie.
    on_frame : callable, optional
        ``on_frame(done, total)`` after each frame file (and once more after the movie).

    Returns
    -------
    dict or None
        The summary that goes into ``report.json``, or None when no frame could be read.
    """
    from ..inbetween import exposure

    out, keys_dir = Path(out), Path(keys_dir)
    folder = out / bio.SEQUENCE_DIR
    sources = _sources(slots, keys_dir, out, key_sha, finished)
    old = bio.read_json_or_none(out / bio.SEQUENCE_LISTING)
    old_rows = {}
    if isinstance(old, dict) and old.get("format") == SEQUENCE_FORMAT and old.get("version") == _VERSION:
        old_rows = {r.get("file"): r for r in old.get("frames", []) if isinstance(r, dict)}
    width = max(4, len(str(len(slots))))
    names = [f"{k:0{width}d}.png" for k in range(1, len(slots) + 1)]
    rows: list[dict[str, Any] | None] = [None] * len(slots)
    size: tuple[int, int] | None = None
    last: int | None = None  # index of the last frame shown from its own source
    pending: list[tuple[int, str]] = []  # leading frames waiting for the first good one

    def hold(k: int, shown: int, missing: str) -> None:
        row = dict(rows[shown], file=names[k], missing=missing)
        rows[k] = row
        if _unchanged(row, old_rows, folder):
            return
        bio.write_bytes_if_changed(folder / names[k], bio.read_bytes(folder / names[shown]))

    for k, src in enumerate(sources):
        row = {"file": names[k], "kind": src.kind, "source": src.name, "sha256": src.sha256}
        missing = src.missing
        if missing is None:
            fresh = not _unchanged(row, old_rows, folder)
            try:
                image = nio.read_image(src.path) if fresh or size is None else None
            except nio.InputError as err:
                image, missing = None, str(err)
            if missing is None:
                shape = image.shape[:2] if image is not None else size
                if size is None:
                    size = shape
                if shape != size:
                    missing = f"{src.name}: expected {size[1]}x{size[0]} like the first frame, got {shape[1]}x{shape[0]}"
                else:
                    rows[k] = row
                    if fresh:
                        data = nio.encode_png(image) if src.kind == "key" else bio.read_bytes(src.path)
                        bio.write_bytes_if_changed(folder / names[k], data)
                    last = k
                    for j, why in pending:
                        hold(j, k, why)
                    pending.clear()
        if missing is not None:
            if last is None:
                pending.append((k, missing))
            else:
                hold(k, last, missing)
        if on_frame is not None:
            on_frame(k + 1, len(slots))
    if size is None:
        return None
    bio.prune_files(folder, r"\d+\.png", names)
    listing: dict[str, Any] = {
        "format": SEQUENCE_FORMAT,
        "version": _VERSION,
        "size": {"width": int(size[1]), "height": int(size[0])},
        "fps": float(fps),
        "on": int(on),
        "frames": rows,
    }
    order = exposure(len(names), on=on).tolist()
    movie = out / bio.SEQUENCE_MP4
    same = isinstance(old, dict) and {k: v for k, v in old.items() if k != "movie"} == listing
    old_movie = old.get("movie", {}) if isinstance(old, dict) else {}
    if not (same and movie.is_file() and nio.file_sha256(movie) == old_movie.get("sha256")):
        bio.write_mp4_stream(movie, _frames_for_movie(folder, [names[i] for i in order]), size=size, fps=fps)
    listing["movie"] = {"file": bio.SEQUENCE_MP4, "frames": len(order), "sha256": nio.file_sha256(movie)}
    bio.write_json(out / bio.SEQUENCE_LISTING, listing)
    if on_frame is not None:
        on_frame(len(slots), len(slots))
    held = sum(1 for r in rows if "missing" in r)
    return {
        "folder": f"{bio.SEQUENCE_DIR}/",
        "listing": bio.SEQUENCE_LISTING,
        "movie": bio.SEQUENCE_MP4,
        "frames": len(rows),
        "held": held,
        "fps": float(fps),
        "on": int(on),
    }


def _unchanged(row: dict[str, Any], old_rows: dict[str, Any], folder: Path) -> bool:
    return old_rows.get(row["file"]) == row and (folder / row["file"]).is_file()
