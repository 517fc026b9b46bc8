"""``nakawari batch KEYS_DIR -o OUT``: match and inbetween a whole cut, resumably, locally or on Dask."""

from __future__ import annotations

import argparse
import os
import time

__all__ = ["register"]

#: Exit code when some pairs failed (recorded in OUT/report.json); 0 = all succeeded,
#: 2 = bad command-line input (nothing written).
EXIT_SOME_FAILED = 1


def _workers(args: argparse.Namespace) -> int:
    from ..io import InputError

    if args.workers is None:
        return os.cpu_count() or 1
    if args.scheduler is not None:
        raise InputError("--workers: expected no --workers with --scheduler (the cluster's workers run the pairs)")
    try:
        workers = int(args.workers)
    except ValueError:
        workers = 0
    if workers < 1:
        raise InputError(f"--workers: expected a whole number of processes >= 1, got {args.workers!r}")
    return workers


def _timeout(args: argparse.Namespace) -> float:
    from ..io import InputError

    try:
        timeout = float(args.connect_timeout)
    except ValueError:
        timeout = -1.0
    if not 0.0 < timeout <= 3600.0:
        raise InputError(f"--connect-timeout: expected seconds in (0, 3600], got {args.connect_timeout!r}")
    return timeout


def cmd_batch(args: argparse.Namespace) -> int:
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

    from ..batch import PairOptions, prepare_batch, run_batch, run_jobs
    from ..io import _batch as bio
    from ._cmd_inbetween import _options

    opts = _options(args)
    workers = _workers(args)
    timeout = _timeout(args)
    options = PairOptions(
        times=tuple(opts["times"].tolist()),
        method=opts["method"],
        preset=opts["preset"],
        interp=opts["interp"],
        ease=opts["ease"],
        unmatched=opts["unmatched"],
        render=opts["render"],
        count=None if opts["spacing"] is not None else len(opts["times"]),
        spacing=opts["spacing"],
        fps=opts["fps"],
        on=opts["on"],
    )
    plan = prepare_batch(args.keys_dir, args.out, options=options, pairs_file=args.pairs)
    jobs = plan.jobs
    results = run_jobs(jobs, workers=workers, scheduler=args.scheduler, timeout=timeout)  # connects to Dask now
    console = Console(stderr=True, quiet=args.quiet, soft_wrap=True)
    where = f"Dask scheduler {args.scheduler}" if args.scheduler else (
        "this process" if workers == 1 or len(jobs) < 2 else f"{min(workers, len(jobs))} local processes")
    console.print(f"batch: {len(plan.pairs)} pairs in {plan.out}; {len(plan.skipped)} complete (skipped), "
                  f"{len(jobs)} to run on {where}", highlight=False)  # fmt: skip
    columns = (
        TextColumn("{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("failed {task.fields[failed]}"),
        TimeElapsedColumn(),
        TextColumn("ETA"),
        TimeRemainingColumn(),
    )
    failed = 0
    t0 = time.perf_counter()
    with Progress(*columns, console=console, transient=False) as bar:
        pairs_task = bar.add_task("pairs", total=len(jobs), failed=0)
        seq_task = None

        def on_result(result) -> None:
            nonlocal failed
            if result.status == "failed":
                failed += 1
                bar.console.print(f"failed {result.name}: {result.error}", highlight=False, markup=False)
            for w in result.warnings:
                bar.console.print(f"warning: {result.name}: {w}", highlight=False, markup=False)
            bar.update(pairs_task, advance=1, failed=failed)

        def on_frame(done: int, total: int) -> None:
            nonlocal seq_task
            if seq_task is None:
                seq_task = bar.add_task("sequence", total=total, failed="-")
            bar.update(seq_task, completed=done)

        report = run_batch(plan, results=results, on_result=on_result, on_frame=on_frame)
    seconds = time.perf_counter() - t0
    s = report["summary"]
    rate = f", {60.0 * s['done'] / seconds:.1f} pairs/min" if s["done"] else ""
    console.print(f"pairs: {s['done']} done, {s['skipped']} skipped, {s['failed']} failed of {s['pairs']} "
                  f"in {seconds:.1f} s{rate}", highlight=False)  # fmt: skip
    seq = report["sequence"]
    if seq is None:
        console.print("sequence: no frame could be read; no sequence written", highlight=False)
    else:
        held = f" ({seq['held']} held for missing frames)" if seq["held"] else ""
        console.print(f"sequence: {seq['frames']} frames{held} in {plan.out / bio.SEQUENCE_DIR}, "
                      f"{plan.out / bio.SEQUENCE_MP4}", highlight=False)  # fmt: skip
    console.print(f"report: {plan.out / bio.REPORT}", highlight=False)
    return EXIT_SOME_FAILED if s["failed"] else 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``batch`` command."""
    from ._cmd_inbetween import add_inbetween_arguments

    p = sub.add_parser(
        "batch",
        help="match and inbetween every pair of a cut, resumably, locally or on a Dask cluster",
        description="Run `nakawari match` and `nakawari inbetween` for each pair of consecutive keyframes of "
        "KEYS_DIR (natural sort order) or each pair of a pairs file, into OUT/<a>__<b>/, then assemble "
        "OUT/sequence/ and OUT/sequence.mp4 and write OUT/report.json. Complete pairs are skipped on a rerun; "
        "corrections saved in a pair folder are honoured. Exit code: 0 if every pair succeeded, 1 if some "
        "failed (see report.json), 2 for bad command-line input. See docs/batch.md.",
    )
    p.add_argument("keys_dir", metavar="KEYS_DIR", help="folder of keyframes (PNG, JPEG, TIFF, BMP, WebP)")
    p.add_argument("-o", "--out", required=True, help="output folder")
    p.add_argument("--pairs", default=None, metavar="FILE",
                   help="CSV (a,b per line) or JSON ([[a, b], ...]) list of pairs of file names in KEYS_DIR")
    p.add_argument("--workers", default=None, metavar="K",
                   help="local worker processes (default: the number of cores; 1 runs in this process)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="run the pairs on an existing Dask cluster, e.g. tcp://10.0.0.5:8786")
    p.add_argument("--connect-timeout", default="10", metavar="SECONDS",
                   help="how long to wait for the Dask scheduler to answer (default %(default)s)")
    add_inbetween_arguments(p)
    p.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")
    p.set_defaults(func=cmd_batch)  # fmt: skip
