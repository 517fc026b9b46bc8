"""The pair job and the executors that run it: serial, local processes, Dask.

:func:`run_pair` does for one pair what ``nakawari match A B -o DIR`` followed by
``nakawari inbetween A B -o DIR`` do, with the same functions (``cli._common.load_pair``,
:func:`nakawari.export.match_outputs`, :func:`nakawari.export.inbetween_outputs`) but
each keyframe analysed once, then writes the pair's manifest last. It takes paths and
options, writes only into its own folder (through :mod:`nakawari.io`) and returns a
:class:`PairResult`; it never raises for a bad pair. The executors call the same
function, so the outputs are the same bytes whichever runs it.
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

from ..inbetween import DEFAULT_INTERP, DEFAULT_RENDER, RENDERS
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
    render: str = DEFAULT_RENDER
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


def _write_pair(job: PairJob, warnings: list[str]) -> tuple[str, ...]:
    """Compute everything in memory, then write the pair's folder, its manifest last."""
    from .. import io as nio
    from ..cli._common import load_pair
    from ..export import InbetweenOptions, inbetween_outputs, match_outputs
    from ..io import _batch as bio
    from ..pipeline import correspond, pair_of
    from ._manifest import corrections_sha256, manifest_document

    def say(message: str) -> None:
        if message.startswith("warning: "):
            warnings.append(message[len("warning: "):])

    o = job.options
    folder = Path(job.folder)
    frames, keys, constraints = load_pair(job.a, job.b, folder, preset=o.preset, same_size=True, say=say)
    fa, fb = frames["a"], frames["b"]
    result = correspond(fa, fb, method=o.method, constraints=constraints, features=pair_of(fa, fb))
    doc, labels, pictures = match_outputs(fa, fb, result, keys=keys, method=o.method, preset=o.preset)
    options = InbetweenOptions(
        times=o.times, method=o.method, preset=o.preset, interp=o.interp, ease=o.ease, spacing=o.spacing,
        unmatched=o.unmatched, render=o.render, fps=o.fps, on=o.on,
    )  # fmt: skip
    files, ib_manifest, _ = inbetween_outputs(fa, fb, result, keys=keys, options=options)
    # The old manifest goes first: from here until the new one is written, the pair is
    # incomplete, so a run killed in between redoes it.
    bio.remove_file(folder / bio.BATCH_MANIFEST)
    nio.write_match_outputs(folder, doc, labels, pictures)
    nio.write_inbetween_outputs(folder, files, ib_manifest)
    written = [nio.CORRESPONDENCE, *(f"labels_{s}.png" for s in labels), *pictures, *files, nio.INBETWEEN_MANIFEST]
    frame_files = [row["png"] for row in ib_manifest["frames"]]
    manifest = manifest_document(
        pair=job.name,
        keys={side: {"name": Path(p).name, "sha256": keys[side]["sha256"]} for side, p in (("a", job.a), ("b", job.b))},
        options=o.document(),
        corrections=corrections_sha256(doc["corrections"]),
        frames=frame_files,
        outputs={name: nio.file_sha256(folder / name) for name in written},
    )  # fmt: skip
    bio.write_json(folder / bio.BATCH_MANIFEST, manifest)
    return tuple(frame_files)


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
