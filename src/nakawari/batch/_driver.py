"""A batch from start to end: plan and check, run the pairs, report, assemble the sequence."""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .. import io as nio
from ..io import _batch as bio
from ._manifest import stale_reason
from ._plan import Pair, consecutive_pairs, pairs_from_rows
from ._run import PairJob, PairOptions, PairResult, run_jobs
from ._sequence import sequence_slots, write_sequence

__all__ = ["REPORT_FORMAT", "BatchPlan", "finish_batch", "prepare_batch", "report_document", "run_batch"]

#: Value of the ``"format"`` key of ``report.json``.
REPORT_FORMAT = "nakawari.batch.report"
_VERSION = 1


@dataclass(frozen=True)
class BatchPlan:
    """The pairs of a batch and, for each, why it runs (None: complete, skipped)."""

    keys_dir: Path
    out: Path
    pairs: tuple[Pair, ...]
    options: PairOptions
    key_sha: dict[str, str | None]
    reasons: dict[str, str | None]
    pairs_file: str | None = None

    @property
    def jobs(self) -> tuple[PairJob, ...]:
        """The pairs to run, in plan order."""
        return tuple(
            PairJob(
                name=p.name,
                a=str(self.keys_dir / p.a),
                b=str(self.keys_dir / p.b),
                folder=str(self.out / p.name),
                options=self.options,
            )
            for p in self.pairs
            if self.reasons[p.name] is not None
        )

    @property
    def skipped(self) -> tuple[str, ...]:
        """The complete pairs, which this run leaves alone."""
        return tuple(p.name for p in self.pairs if self.reasons[p.name] is None)


def _sha_or_none(path: Path) -> str | None:
    try:
        return nio.file_sha256(path)
    except OSError:
        return None


def prepare_batch(
    keys_dir: str | os.PathLike[str],
    out: str | os.PathLike[str],
    *,
    options: PairOptions,
    pairs_file: str | os.PathLike[str] | None = None,
) -> BatchPlan:
    """List the pairs and check which are already complete; writes nothing.

    Parameters
    ----------
    keys_dir : path
        Folder of keyframes (PNG, JPEG, TIFF, BMP, WebP), taken in natural sort order.
    out : path
        Output folder; pair ``a``, ``b`` goes into ``out/<a>__<b>/``.
    options : PairOptions
    pairs_file : path, optional
        CSV or JSON list of pairs (file names in ``keys_dir``) instead of consecutive keys.

    Raises
    ------
    InputError
        Missing KEYS_DIR, fewer than two keyframes, a bad pairs file, OUT not a folder.
    """
    keys = Path(keys_dir).resolve()
    names = bio.list_keyframes(keys)
    where = Path(pairs_file) if pairs_file is not None else keys
    try:
        if pairs_file is None:
            pairs = consecutive_pairs(names)
        else:
            pairs = pairs_from_rows(bio.read_pairs_file(pairs_file), names)
    except ValueError as err:
        if isinstance(err, nio.InputError):
            raise
        raise nio.InputError(f"{where}: {err}") from None
    target = Path(out).resolve()
    if target.exists() and not target.is_dir():
        raise nio.InputError(f"{target}: not a folder")
    used = sorted({n for p in pairs for n in (p.a, p.b)})
    key_sha = {n: _sha_or_none(keys / n) for n in used}
    doc = options.document()
    reasons = {
        p.name: stale_reason(target / p.name, key_sha={"a": key_sha[p.a], "b": key_sha[p.b]}, options=doc)
        for p in pairs
    }
    return BatchPlan(keys, target, pairs, options, key_sha, reasons, None if pairs_file is None else str(Path(pairs_file).resolve()))


def report_document(plan: BatchPlan, results: dict[str, PairResult], *, sequence: dict[str, Any] | None, finished: bool) -> dict[str, Any]:
    """The ``report.json`` document (pure; no timings, so runs compare byte for byte)."""
    rows = []
    counts = {"done": 0, "skipped": 0, "failed": 0, "pending": 0}
    for p in plan.pairs:
        row: dict[str, Any] = {"pair": p.name, "a": p.a, "b": p.b}
        reason = plan.reasons[p.name]
        if reason is None:
            row["status"] = "skipped"
        elif p.name in results:
            r = results[p.name]
            row.update(status=r.status, reason=reason)
            if r.error is not None:
                row["error"] = r.error
            if r.warnings:
                row["warnings"] = list(r.warnings)
        else:
            row.update(status="pending", reason=reason)
        counts[row["status"]] += 1
        rows.append(row)
    return {
        "format": REPORT_FORMAT,
        "version": _VERSION,
        "finished": finished,
        "keys_dir": str(plan.keys_dir),
        "pairs_file": plan.pairs_file,
        "options": plan.options.document(),
        "summary": {"pairs": len(plan.pairs), **counts},
        "pairs": rows,
        "sequence": sequence,
    }


def finish_batch(
    plan: BatchPlan,
    results: dict[str, PairResult],
    *,
    on_frame: Callable[[int, int], None] | None = None,
) -> dict[str, Any]:
    """Assemble the sequence from every complete pair and write the final report."""
    finished: dict[str, dict[str, Any]] = {}
    for p in plan.pairs:
        r = results.get(p.name)
        if plan.reasons[p.name] is None or (r is not None and r.status == "done"):
            manifest = bio.read_json_or_none(plan.out / p.name / bio.BATCH_MANIFEST)
            if isinstance(manifest, dict):
                finished[p.name] = manifest
    slots = sequence_slots(plan.pairs, len(plan.options.times))
    sequence = write_sequence(
        plan.out,
        keys_dir=plan.keys_dir,
        slots=slots,
        key_sha=plan.key_sha,
        finished=finished,
        fps=plan.options.fps,
        on=plan.options.on,
        on_frame=on_frame,
    )
    doc = report_document(plan, results, sequence=sequence, finished=True)
    bio.write_json(plan.out / bio.REPORT, doc)
    return doc


def run_batch(
    plan: BatchPlan,
    *,
    workers: int = 1,
    scheduler: str | None = None,
    timeout: float = 10.0,
    results: Iterable[PairResult] | None = None,
    on_result: Callable[[PairResult], None] | None = None,
    on_frame: Callable[[int, int], None] | None = None,
    report_every: float = 10.0,
) -> dict[str, Any]:
    """Run the stale pairs of ``plan``, then :func:`finish_batch`; returns the report.

    ``report.json`` is written when the run starts (``"finished": false``), at most every
    ``report_every`` seconds while pairs finish, and at the end. A failed pair is recorded
    and the others go on.

    Parameters
    ----------
    plan : BatchPlan
        From :func:`prepare_batch`.
    workers, scheduler, timeout
        See :func:`nakawari.batch.run_jobs`.
    results : iterable of PairResult, optional
        The results of ``run_jobs(plan.jobs, ...)`` started by the caller (then
        ``workers``, ``scheduler`` and ``timeout`` are not used).
    on_result : callable, optional
        Called with each :class:`PairResult` as its pair finishes.
    on_frame : callable, optional
        Progress of the sequence, see :func:`write_sequence`.
    """
    jobs = plan.jobs
    done: dict[str, PairResult] = {}
    stream = results if results is not None else run_jobs(jobs, workers=workers, scheduler=scheduler, timeout=timeout)
    plan.out.mkdir(parents=True, exist_ok=True)
    bio.write_json(plan.out / bio.REPORT, report_document(plan, done, sequence=None, finished=False))
    last = time.monotonic()
    for result in stream:
        done[result.name] = result
        if on_result is not None:
            on_result(result)
        if time.monotonic() - last >= report_every:
            bio.write_json(plan.out / bio.REPORT, report_document(plan, done, sequence=None, finished=False))
            last = time.monotonic()
    return finish_batch(plan, done, on_frame=on_frame)
