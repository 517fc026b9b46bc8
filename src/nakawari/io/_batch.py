"""The ``batch`` output folder: keyframe listing, pairs files, manifests, report, sequence.

``nakawari batch KEYS_DIR -o OUT`` writes one ``nakawari match``/``inbetween`` folder per
pair, ``OUT/<a>__<b>/``, plus ``batch.json`` in it (the pair's manifest, written last),
``OUT/report.json``, ``OUT/sequence/NNNN.png``, ``OUT/sequence.json`` and
``OUT/sequence.mp4``. The formats are documented in ``docs/batch.md``. Every file is
written atomically; nothing here decides what to compute (see :mod:`nakawari.batch`).
"""

from __future__ import annotations

import csv
import io as _stdio
import json
import os
import re
import tempfile
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np

from ._atomic import _umask, write_bytes_atomic
from ._images import InputError

__all__ = sorted(
    [
        "BATCH_MANIFEST",
        "IMAGE_SUFFIXES",
        "REPORT",
        "SEQUENCE_DIR",
        "SEQUENCE_LISTING",
        "SEQUENCE_MP4",
        "list_keyframes",
        "prune_files",
        "read_bytes",
        "read_json_or_none",
        "read_pairs_file",
        "remove_file",
        "write_json",
        "write_bytes_if_changed",
        "write_mp4_stream",
    ]
)

#: The per-pair manifest, written last into ``OUT/<a>__<b>/``.
BATCH_MANIFEST = "batch.json"
#: The batch report, ``OUT/report.json``.
REPORT = "report.json"
#: The folder of the assembled sequence, ``OUT/sequence/``.
SEQUENCE_DIR = "sequence"
#: The listing of the sequence's frames, ``OUT/sequence.json``.
SEQUENCE_LISTING = "sequence.json"
#: The sequence as a movie, ``OUT/sequence.mp4``.
SEQUENCE_MP4 = "sequence.mp4"
#: File name endings taken as keyframes in KEYS_DIR (case-insensitive).
IMAGE_SUFFIXES: tuple[str, ...] = (".bmp", ".jpeg", ".jpg", ".png", ".tif", ".tiff", ".webp")


def list_keyframes(keys_dir: str | os.PathLike[str]) -> tuple[str, ...]:
    """Names of the image files directly in ``keys_dir`` (not hidden), sorted by code point.

    Raises
    ------
    InputError
        If ``keys_dir`` is not a folder.
    """
    d = Path(keys_dir)
    if not d.is_dir():
        raise InputError(f"{d}: no such folder" if not d.exists() else f"{d}: not a folder")
    names = [
        p.name
        for p in d.iterdir()
        if not p.name.startswith(".") and p.suffix.lower() in IMAGE_SUFFIXES and p.is_file()
    ]
    return tuple(sorted(names))


def _csv_rows(path: Path, text: str) -> list[tuple[str, list[str]]]:
    rows = []
    for number, row in enumerate(csv.reader(_stdio.StringIO(text)), start=1):
        cells = [c.strip() for c in row]
        if not any(cells) or cells[0].startswith("#"):
            continue
        if not rows and [c.lower() for c in cells] == ["a", "b"]:
            continue  # header
        rows.append((f"line {number}", cells))
    return rows


def _json_rows(path: Path, text: str) -> list[tuple[str, list[str]]]:
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as err:
        raise InputError(f"{path}: not valid JSON ({err})") from None
    if isinstance(doc, dict) and "pairs" in doc:
        doc = doc["pairs"]
    if not isinstance(doc, list):
        raise InputError(f"{path}: expected a list of pairs [[a, b], ...] or {{\"pairs\": [...]}}, got {type(doc).__name__}")
    rows = []
    for k, item in enumerate(doc, start=1):
        if isinstance(item, dict) and set(item) == {"a", "b"}:
            item = [item["a"], item["b"]]
        if not isinstance(item, list) or not all(isinstance(x, str) for x in item):
            raise InputError(f"{path}: item {k}: expected [a, b] or {{\"a\": a, \"b\": b}} with file names, got {json.dumps(item)[:80]}")
        rows.append((f"item {k}", [x.strip() for x in item]))
    return rows


def read_pairs_file(path: str | os.PathLike[str]) -> list[tuple[str, list[str]]]:
    """Read a pairs file: ``.csv`` rows ``a,b`` or a ``.json`` list of ``[a, b]``.

    A CSV may start with the header ``a,b``; blank lines and lines starting with ``#`` are
    skipped. JSON is ``[["k1.png", "k2.png"], ...]``, ``[{"a": ..., "b": ...}, ...]`` or
    ``{"pairs": [...]}``. Names are checked by :func:`nakawari.batch.pairs_from_rows`.

    Returns
    -------
    list of (str, list of str)
        Where each row came from (``"line 3"``, ``"item 2"``) and its cells.

    Raises
    ------
    InputError
        Missing or unreadable file, unknown suffix, malformed JSON.
    """
    p = Path(path)
    if not p.is_file():
        raise InputError(f"{p}: no such file")
    reader = {".csv": _csv_rows, ".json": _json_rows}.get(p.suffix.lower())
    if reader is None:
        raise InputError(f"{p}: expected a .csv or .json pairs file, got {p.suffix or 'no suffix'!r}")
    try:
        text = p.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as err:
        raise InputError(f"{p}: not a readable text file ({err.__class__.__name__}: {err})") from None
    return reader(p, text)


def read_json_or_none(path: str | os.PathLike[str]) -> Any:
    """The decoded JSON at ``path``, or None when it is missing or not valid JSON."""
    try:
        return json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError):
        return None


def read_bytes(path: str | os.PathLike[str]) -> bytes:
    """The bytes of a file (raises InputError naming it when missing or unreadable)."""
    try:
        return Path(path).read_bytes()
    except OSError as err:
        raise InputError(f"{path}: not readable ({err.__class__.__name__}: {err.strerror or err})") from None


def write_json(path: str | os.PathLike[str], doc: Any) -> bool:
    """Write ``doc`` as indented UTF-8 JSON (one trailing newline), see :func:`write_bytes_if_changed`."""
    return write_bytes_if_changed(path, (json.dumps(doc, indent=1) + "\n").encode("utf-8"))


def remove_file(path: str | os.PathLike[str]) -> None:
    """Remove a file if it exists."""
    try:
        os.unlink(path)
    except FileNotFoundError:
        pass


def write_bytes_if_changed(path: str | os.PathLike[str], data: bytes) -> bool:
    """Write ``data`` atomically unless the file already holds exactly these bytes.

    Returns True when the file was written. An unchanged file keeps its inode and mtime.
    """
    p = Path(path)
    try:
        if p.stat().st_size == len(data) and p.read_bytes() == data:
            return False
    except OSError:
        pass
    write_bytes_atomic(p, data)
    return True


def prune_files(folder: str | os.PathLike[str], pattern: str, keep: Iterable[str]) -> list[str]:
    """Remove the files of ``folder`` whose names fully match ``pattern`` and are not in ``keep``."""
    d = Path(folder)
    if not d.is_dir():
        return []
    rx, kept, gone = re.compile(pattern), set(keep), []
    for p in sorted(d.iterdir()):
        if rx.fullmatch(p.name) and p.name not in kept and p.is_file():
            p.unlink()
            gone.append(p.name)
    return gone


def write_mp4_stream(path: str | os.PathLike[str], frames: Iterable[np.ndarray], *, size: tuple[int, int], fps: float) -> None:
    """Encode frames one at a time into an H.264 MP4 at ``path``, atomically.

    The encoder settings are those of :func:`nakawari.export._animation.encode_mp4`
    (libx264, yuv420p, CRF 18, one thread, bit-exact), so the bytes are deterministic; unlike
    it, the frames are streamed, so a sequence of thousands of frames never sits in memory.

    Parameters
    ----------
    path : path-like
        Destination; the movie is written to a temporary file beside it and renamed.
    frames : iterable of (H, W, 3) uint8
        Every frame of ``size``; odd sizes are padded with white to even (H.264 needs it).
    size : (int, int)
        ``(height, width)`` of the frames.
    fps : float
        Frames per second, 1..120.
    """
    from ..export._animation import even_size, mp4_writer

    if not 1.0 <= float(fps) <= 120.0:
        raise ValueError(f"fps: expected 1..120 frames per second, got {fps!r}")
    h, w = int(size[0]), int(size[1])
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp.mp4", dir=target.parent)
    os.close(fd)
    try:
        writer = mp4_writer(tmp, width=w + w % 2, height=h + h % 2, fps=fps)
        for k, frame in enumerate(frames):
            if frame.shape != (h, w, 3) or frame.dtype != np.uint8:
                raise ValueError(f"frames: expected ({h}, {w}, 3) uint8, got {frame.shape} {frame.dtype} at frame {k}")
            writer.send(np.ascontiguousarray(even_size(frame)))
        writer.close()
        with open(tmp, "rb") as handle:
            os.fsync(handle.fileno())
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, target)
    except BaseException:
        remove_file(tmp)
        raise

