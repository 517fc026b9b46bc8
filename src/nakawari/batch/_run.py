"""The pair job and the executors that run it: serial, local processes, Dask.

:func:`run_pair` does for one pair what ``nakawari match A B -o DIR`` followed by
``nakawari inbetween A B -o DIR`` do, with each keyframe analysed once, then writes the
pair's manifest last. It takes paths and options, writes only into its own folder
(through :mod:`nakawari.io`) and returns a :class:`PairResult`; it never raises for a bad
pair. The executors call the same function, so the outputs are the same bytes whichever
runs it.
"""

from __future__ import annotations

import multiprocessing
import os
import time
import traceback
from collections.abc import Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..inbetween import DEFAULT_INTERP, RENDERS
from ..match import DEFAULT_METHOD

__all__ = ["PairJob", "PairOptions", "PairResult", "run_jobs", "run_pair"]


@dataclass(frozen=True)
class PairOptions:
    """Options of every pair of a batch (those of ``nakawari match`` and ``inbetween``).

    ``times`` are the inbetweens' times in (0, 1), from
    :func:`nakawari.inbetween.frame_times`; ``count``/``spacing``/``ease`` are recorded
    as given. ``on`` is 1 (ones) or 2 (twos).
    """

    times: tuple[float, ...]
    method: str = DEFAULT_METHOD
    preset: str = "default"
    interp: str = DEFAULT_INTERP
    ease: str = "none"
    unmatched: str = "fade"
    render: str = RENDERS[0]
    count: int | None = None
    spacing: tuple[float, ...] | None = None
    fps: float = 24.0
    on: int = 1

    def __post_init__(self) -> None:
        from ..inbetween import EASES, INTERPS, UNMATCHED
        from ..label import PRESETS
        from ..match import METHODS

        times = tuple(float(t) for t in self.times)
        if not times or any(not 0.0 < t < 1.0 for t in times) or any(b <= a for a, b in zip(times, times[1:])):
            raise ValueError(f"times: expected increasing times strictly between 0 and 1, got {times!r}")
        object.__setattr__(self, "times", times)
        for name, allowed in (("method", METHODS), ("preset", tuple(sorted(PRESETS))), ("interp", INTERPS),
                              ("ease", EASES), ("unmatched", UNMATCHED), ("render", RENDERS)):  # fmt: skip
            if getattr(self, name) not in allowed:
                raise ValueError(f"{name}: expected one of {', '.join(allowed)}, got {getattr(self, name)!r}")
        if not 1.0 <= float(self.fps) <= 120.0:
            raise ValueError(f"fps: expected 1..120, got {self.fps!r}")
        object.__setattr__(self, "fps", float(self.fps))
        if self.on not in (1, 2):
            raise ValueError(f"on: expected 1 (ones) or 2 (twos), got {self.on!r}")
        if self.spacing is not None:
            object.__setattr__(self, "spacing", tuple(float(x) for x in self.spacing))

    def document(self) -> dict[str, Any]:
        """The options as recorded in every pair's manifest (with nakawari's version)."""
        from .. import __version__

        return {
            "nakawari": __version__,
            "method": self.method,
            "preset": self.preset,
            "interp": self.interp,
            "ease": self.ease,
            "unmatched": self.unmatched,
            "render": self.render,
            "count": self.count,
            "spacing": None if self.spacing is None else list(self.spacing),
            "times": list(self.times),
            "fps": self.fps,
            "on": self.on,
        }


@dataclass(frozen=True)
class PairJob:
    """One pair to run: absolute keyframe paths, its folder, the options."""

    name: str
    a: str
    b: str
    folder: str
    options: PairOptions


@dataclass(frozen=True)
class PairResult:
    """What became of one pair. ``seconds`` is wall time, reported on stderr only."""

    name: str
    status: str  # "done" or "failed"
    frames: tuple[str, ...] = ()
    error: str | None = None
    warnings: tuple[str, ...] = ()
    seconds: float = field(default=0.0, compare=False)


def _pair_files(job: PairJob, warnings: list[str]) -> tuple[dict, dict, dict, dict, dict, list[str], dict]:
    """Everything the pair writes, computed in memory (no output written yet)."""
    from .. import export
    from .. import inbetween as ib
    from .. import io as nio
    from ..cli._cmd_match import _constraints_from
    from ..export._animation import encode_gif, encode_mp4
    from ..export._svg import COORDINATES_NOTE, animated_svg, frame_svg
    from ..pipeline import analyse_frame, correspond, pair_of

    opts = job.options
    paths = {"a": job.a, "b": job.b}
    images = {side: nio.read_image(p) for side, p in paths.items()}
    if images["a"].shape != images["b"].shape:
        ha, wa = images["a"].shape[:2]
        hb, wb = images["b"].shape[:2]
        raise nio.InputError(f"{job.b}: expected the size of {job.a} ({wa}x{ha}), got {wb}x{hb}")
    frames = {}
    for side, path in paths.items():
        try:
            frames[side] = analyse_frame(images[side], preset=opts.preset)
        except ValueError as err:
            raise nio.InputError(f"{path}: {err}") from None
    fa, fb = frames["a"], frames["b"]
    sha = {side: nio.file_sha256(p) for side, p in paths.items()}
    corr, found = nio.read_corrections(job.folder, sha_a=sha["a"], sha_b=sha["b"])
    warnings.extend(found)
    constraints = _constraints_from(corr, fa.labeling.n, fb.labeling.n, warnings.append)
    result = correspond(fa, fb, method=opts.method, constraints=constraints, features=pair_of(fa, fb))
    m = result.matching
    # --- what `nakawari match` writes
    doc = nio.correspondence_document(
        frames={s: {"path": Path(p).resolve(), "sha256": sha[s]} for s, p in paths.items()},
        labelings={"a": fa.labeling, "b": fb.labeling},
        strokes={"a": fa.strokes, "b": fb.strokes},
        correspondence=result,
        method=opts.method,
        preset=opts.preset,
    )
    pictures = {
        "areas.png": export.areas_figure(fa.labeling, fb.labeling, m),
        "strokes.png": export.strokes_figure(
            fa.labeling.labels.shape, fa.strokes, fb.labeling.labels.shape, fb.strokes, result.strokes
        ),
    }
    labels = {"a": fa.labeling.labels, "b": fb.labeling.labels}
    # --- what `nakawari inbetween` writes (mirrors cli/_cmd_inbetween.py's cmd_inbetween)
    plan = ib.plan_inbetween(fa, fb, result, interp=opts.interp)
    times = list(opts.times)
    drawn = ib.inbetween_frames(plan, times, unmatched=opts.unmatched, render=opts.render, keys=(images["a"], images["b"]))
    key_a = ib.interpolate(plan, 0.0)
    key_b = ib.interpolate(plan, 1.0)
    ids = {tr.id: (tr.stroke_a, tr.stroke_b) for tr in plan.tracks}
    width = max(2, len(str(len(times))))
    files: dict[str, bytes | str] = {}
    frame_rows = []
    for k, (t, (strokes, image)) in enumerate(zip(times, drawn), start=1):
        stem = f"inbetween_{k:0{width}d}"
        files[f"{stem}.png"] = nio.encode_png(image)
        files[f"{stem}.svg"] = frame_svg(strokes, title=f"{stem} t={t:.4f}", stroke_ids=ids)
        frame_rows.append({"png": f"{stem}.png", "svg": f"{stem}.svg", "t": round(t, 6)})
    files["strokes_a.svg"] = frame_svg(key_a, title="key A strokes", stroke_ids=ids)
    files["strokes_b.svg"] = frame_svg(key_b, title="key B strokes", stroke_ids=ids)
    drawings = [images["a"], *[im for _, im in drawn], images["b"]]
    hold = 1.0 / opts.fps * opts.on
    files["animation.gif"] = encode_gif(drawings, durations_ms=[1000.0 * hold] * len(drawings))
    sequence = ib.exposure(len(drawings), on=opts.on)
    files["animation.mp4"] = encode_mp4([drawings[i] for i in sequence.tolist()], fps=opts.fps)
    files["animation.svg"] = animated_svg(
        [key_a, *[s for s, _ in drawn], key_b], [hold] * len(drawings), title="nakawari inbetween"
    )
    proximity = [[tr.stroke_a, tr.stroke_b] for tr in plan.tracks if tr.source == "proximity"]
    ib_manifest = {
        "format": "nakawari.inbetween",
        "version": 1,
        "coordinates": "SVG paths: " + COORDINATES_NOTE,
        "keys": {s: {"path": str(Path(p).resolve()), "sha256": sha[s]} for s, p in paths.items()},
        "size": {"width": int(images["a"].shape[1]), "height": int(images["a"].shape[0])},
        "method": opts.method,
        "preset": opts.preset,
        "interp": opts.interp,
        "ease": opts.ease,
        "spacing": None if opts.spacing is None else list(opts.spacing),
        "unmatched_mode": opts.unmatched,
        "render": opts.render,
        "fps": opts.fps,
        "on": opts.on,
        "frames": frame_rows,
        "sequence": ["key_a" if i == 0 else "key_b" if i == len(drawings) - 1 else frame_rows[i - 1]["png"]
                     for i in sequence.tolist()],
        "stroke_pairs": len(result.strokes.pairs),
        "proximity_pairs": proximity,
        "unmatched": {"a": list(plan.unmatched_a), "b": list(plan.unmatched_b)},
    }  # fmt: skip
    return doc, labels, pictures, files, ib_manifest, [r["png"] for r in frame_rows], sha


def _write_pair(job: PairJob, warnings: list[str]) -> tuple[str, ...]:
    from .. import io as nio
    from ..io import _batch as bio
    from ..io._inbetween import INBETWEEN_MANIFEST, write_inbetween_outputs
    from ._manifest import corrections_sha256, manifest_document

    doc, labels, pictures, files, ib_manifest, frames, sha = _pair_files(job, warnings)
    folder = Path(job.folder)
    # The old manifest goes first: from here until the new one is written, the pair is
    # incomplete, so a run killed in between redoes it.
    bio.remove_file(folder / bio.BATCH_MANIFEST)
    nio.write_match_outputs(folder, doc, labels, pictures)
    write_inbetween_outputs(folder, files, ib_manifest)
    written = [nio.CORRESPONDENCE, *(f"labels_{s}.png" for s in labels), *pictures, *files, INBETWEEN_MANIFEST]
    outputs = {name: nio.file_sha256(folder / name) for name in written}
    manifest = manifest_document(
        pair=job.name,
        keys={s: {"name": Path(p).name, "sha256": sha[s]} for s, p in (("a", job.a), ("b", job.b))},
        options=job.options.document(),
        corrections=corrections_sha256(doc["corrections"]),
        frames=frames,
        outputs=outputs,
    )
    bio.write_json(folder / bio.BATCH_MANIFEST, manifest)
    return tuple(frames)


def run_pair(job: PairJob) -> PairResult:
    """Match and inbetween one pair into ``job.folder``; never raises for a bad pair.

    Bad input (an unreadable keyframe, a frame without closed areas, keyframes of
    different sizes) and unexpected errors alike come back as a ``"failed"`` result with
    a one-line error (unexpected errors also carry the traceback's last line).
    Corrections saved in ``job.folder/correspondence.json`` are honoured.
    """
    from ..io import InputError

    t0 = time.perf_counter()
    warnings: list[str] = []
    try:
        frames = _write_pair(job, warnings)
    except InputError as err:
        return PairResult(job.name, "failed", error=str(err), warnings=tuple(warnings), seconds=time.perf_counter() - t0)
    except Exception as err:  # noqa: BLE001 - a bug on one pair must not stop the batch
        where = traceback.extract_tb(err.__traceback__)[-1]
        error = f"{err.__class__.__name__}: {err} (at {Path(where.filename).name}:{where.lineno})"
        return PairResult(job.name, "failed", error=error, warnings=tuple(warnings), seconds=time.perf_counter() - t0)
    return PairResult(job.name, "done", frames=frames, warnings=tuple(warnings), seconds=time.perf_counter() - t0)


def _serial(jobs: Sequence[PairJob]) -> Iterator[PairResult]:
    for job in jobs:
        yield run_pair(job)


def _collect(future: Any, job: PairJob, where: str) -> PairResult:
    """The future's result; a lost worker (killed, out of memory) fails only its pairs."""
    try:
        return future.result()
    except Exception as err:  # noqa: BLE001 - run_pair itself never raises
        return PairResult(job.name, "failed", error=f"{where} lost ({err.__class__.__name__}: {err})")


def _processes(jobs: Sequence[PairJob], workers: int) -> Iterator[PairResult]:
    # "spawn": fresh interpreters, no locks inherited from the parent's threads (rich's
    # refresh thread, OpenCV's pool); the workers start like Dask's would.
    context = multiprocessing.get_context("spawn")
    pool = ProcessPoolExecutor(max_workers=min(workers, len(jobs)), mp_context=context)
    try:
        futures = {pool.submit(run_pair, job): job for job in jobs}
        for future in as_completed(futures):
            yield _collect(future, futures[future], "worker process")
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def _connect(address: str, timeout: float):
    from distributed import Client

    from ..io import InputError

    try:
        return Client(address, timeout=timeout, set_as_default=False)
    except (OSError, TimeoutError, ValueError) as err:
        raise InputError(f"--scheduler: cannot reach a Dask scheduler at {address} ({err.__class__.__name__}: {err})") from None


def _dask(jobs: Sequence[PairJob], client) -> Iterator[PairResult]:
    from distributed import as_completed as dask_completed

    try:
        token = f"{os.getpid()}-{time.time_ns()}"
        futures = {client.submit(run_pair, job, key=f"nakawari-pair-{job.name}-{token}", pure=False): job for job in jobs}
        for future in dask_completed(futures, loop=client.loop):
            yield _collect(future, futures[future], "Dask worker")
    finally:
        client.close()


def run_jobs(
    jobs: Sequence[PairJob],
    *,
    workers: int = 1,
    scheduler: str | None = None,
    timeout: float = 10.0,
) -> Iterator[PairResult]:
    """Run the pair jobs, yielding each result as its pair finishes.

    The Dask scheduler is contacted before this returns, so an unreachable one fails
    before any pair starts.

    Parameters
    ----------
    jobs : sequence of PairJob
    workers : int
        Without ``scheduler``: 1 runs the pairs one after the other in this process, more
        runs them on a local pool of that many processes (never more than there are jobs).
    scheduler : str, optional
        Address of a running Dask scheduler, e.g. ``tcp://10.0.0.5:8786``; the pairs are
        submitted to its workers, which must import nakawari and see the same paths.
    timeout : float
        Seconds to wait for the scheduler to answer.

    Raises
    ------
    ValueError
        ``workers`` is not a positive int.
    InputError
        The scheduler cannot be reached.
    """
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"workers: expected an int >= 1, got {workers!r}")
    if not jobs:
        return iter(())
    if scheduler is not None:
        return _dask(jobs, _connect(scheduler, timeout))
    if min(workers, len(jobs)) == 1:
        return _serial(jobs)
    return _processes(jobs, workers)
