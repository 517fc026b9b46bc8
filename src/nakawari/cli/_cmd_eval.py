"""``nakawari eval``: score matching methods on real data sets and synthetic suites.

``nakawari eval --methods s,sc,scd,overlap --data ../shared/data/real/cels`` and
``nakawari eval --methods s,sc,scd,overlap --synthetic ca,cb,cc,cd --count 20 --seed 0``
print the paper's tables (rows = methods, columns = data sets or cuts) on stdout;
``--json FILE`` also writes every score.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Iterator
from pathlib import Path

from ._cmd_synth import parse_list, parse_size

__all__ = ["register"]

_IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".webp")


def _real_dataset(path: str) -> list[tuple[Path, Path]]:
    """(line, gt) file pairs of a ``line/`` + ``gt/`` folder, in name order."""
    from ..io import InputError

    root = Path(path)
    if not root.is_dir():
        raise InputError(f"{root}: no such folder")
    line, gt = root / "line", root / "gt"
    for sub in (line, gt):
        if not sub.is_dir():
            raise InputError(f"{root}: expected sub-folders line/ and gt/, {sub.name}/ is missing")
    names = sorted(p.name for p in line.iterdir() if p.is_file() and p.suffix.lower() in _IMAGE_SUFFIXES)
    if len(names) < 2:
        raise InputError(f"{line}: expected at least 2 frames, found {len(names)}")
    missing = [n for n in names if not (gt / n).is_file()]
    if missing:
        raise InputError(f"{gt}: no ground truth for {missing[0]}" + (f" (and {len(missing) - 1} more)" if len(missing) > 1 else ""))
    return [(line / n, gt / n) for n in names]


def _frames(files: list[tuple[Path, Path]]) -> Iterator[tuple[str, object, object]]:
    from ..io import read_image

    for line, gt in files:
        yield str(line), read_image(line), read_image(gt)


def _check_json_target(path: str | None) -> None:
    from ..io import InputError

    if path is None:
        return
    p = Path(path)
    if p.is_dir():
        raise InputError(f"{p}: is a folder, expected a file name for --json")
    if not p.parent.is_dir():
        raise InputError(f"{p}: folder {p.parent} does not exist")


def cmd_eval(args: argparse.Namespace) -> int:
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from .. import evaluate as ev
    from .. import io as nio
    from .. import synth

    methods = parse_list(args.methods, ev.method_names(), "--methods")
    if not methods:
        raise nio.InputError(f"--methods: expected names from {', '.join(ev.method_names())}, got none")
    kinds = parse_list(args.synthetic, synth.KINDS, "--synthetic") if args.synthetic else ()
    degradations = parse_list(args.degrade, synth.DEGRADATIONS, "--degrade") if args.degrade else ()
    size = parse_size(args.size)
    if not args.data and not kinds:
        raise nio.InputError("eval: nothing to evaluate, give --data FOLDER and/or --synthetic KINDS")
    if kinds and args.count < 1:
        raise nio.InputError(f"--count: expected an int >= 1, got {args.count}")
    if args.seed < 0:
        raise nio.InputError(f"--seed: expected an int >= 0, got {args.seed}")
    _check_json_target(args.json)
    datasets = [(str(Path(d).name or d), _real_dataset(d)) for d in args.data or []]
    names = [n for n, _ in datasets]
    if len(set(names)) != len(names):
        raise nio.InputError(f"--data: two data sets have the same folder name {names!r}")
    suites = []
    for kind in kinds:
        try:
            suites.append(synth.generate_suite(kind, count=args.count, seed=args.seed, size=size, degradations=degradations))
        except ValueError as err:
            raise nio.InputError(f"--synthetic: {err}") from None
    total = sum(len(f) + (len(f) - 1) * len(methods) for _, f in datasets)
    total += len(kinds) * args.count * (2 + len(methods))

    frames: list = []
    pairs: list = []
    console = Console(file=sys.stderr)
    columns = (TextColumn("{task.description:<28}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn())
    with Progress(*columns, console=console, disable=args.quiet, transient=False) as bar:
        task = bar.add_task("eval", total=total)

        def step(text: str) -> None:
            bar.update(task, advance=1, description=text[:28])

        for name, files in datasets:
            f, p = ev.evaluate_sequence(_frames(files), methods, dataset=name, preset=args.preset, step=step)
            frames += f
            pairs += p
        for suite in suites:
            f, p = ev.evaluate_cases(suite, methods, preset=args.preset, corrections=not args.no_corrections, step=step)
            frames += f
            pairs += p
    print(ev.format_tables(frames, pairs), end="")
    if args.json:
        meta = {
            "command": "eval",
            "methods": list(methods),
            "preset": args.preset,
            "data": list(args.data or []),
            "synthetic": {
                "kinds": list(kinds),
                "count": args.count,
                "seed": args.seed,
                "size": list(size),
                "degradations": list(degradations),
                "corrections": not args.no_corrections,
            }
            if kinds
            else None,
            "coordinates": "row-col",
        }
        doc = ev.results_document(frames, pairs, meta=meta)
        nio.write_text_atomic(args.json, json.dumps(doc, indent=1, allow_nan=False) + "\n")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``eval`` command."""
    from ..evaluate import method_names
    from ..label import PRESETS
    from ..synth import DEGRADATIONS, KINDS

    p = sub.add_parser(
        "eval",
        help="score matching methods on data sets with ground truth",
        description="Run matching methods over real data sets (folders with line/ and gt/, "
        "frames in name order, consecutive pairs) and/or synthetic suites, and print the "
        "paper's tables: rows = methods, columns = data sets or cuts.",
    )
    p.add_argument(
        "--methods",
        default=",".join(method_names()),
        metavar="NAMES",
        help="comma list of methods (default: %(default)s)",
    )
    p.add_argument("--data", action="append", metavar="FOLDER", help="a data set folder with line/ and gt/ (repeatable)")
    p.add_argument("--synthetic", default="", metavar="KINDS", help=f"comma list of synthetic cuts: {','.join(KINDS)}")
    p.add_argument("--count", type=int, default=20, help="synthetic cases per kind (default: %(default)s)")
    p.add_argument("--seed", type=int, default=0, help="seed of the first synthetic case (default: %(default)s)")
    p.add_argument("--size", default="720x960", metavar="HxW", help="synthetic frame size (default: %(default)s)")
    p.add_argument("--degrade", default="", metavar="NAMES", help=f"synthetic degradations: {','.join(DEGRADATIONS)}")
    p.add_argument("--no-corrections", action="store_true", help="skip the simulated user (faster)")
    p.add_argument("--preset", choices=sorted(PRESETS), default="default", help="labeling constants (default: %(default)s)")
    p.add_argument("--json", metavar="FILE", help="also write every score as JSON")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")
    p.set_defaults(func=cmd_eval)
