"""``nakawari match A B -o OUT``: closed-area and stroke correspondence of two keyframes."""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path

from ._common import Progress

__all__ = ["register"]


def _constraints_from(corr: dict, n_a: int, n_b: int, say: Callable[[str], None]):
    """Deprecated alias of :meth:`nakawari.match.Constraints.from_corrections`."""
    from ..match import Constraints

    constraints, warnings = Constraints.from_corrections(corr, n_a, n_b)
    for w in warnings:
        say(f"warning: {w}")
    return constraints


def cmd_match(args: argparse.Namespace) -> int:
    from .. import export
    from .. import io as nio
    from ..pipeline import analyse_frame, correspond, pair_of

    say = Progress(args.quiet)
    out = Path(args.out)
    frames = {}
    for side, path in (("a", args.a), ("b", args.b)):
        image = nio.read_image(path)
        say(f"frame {side}: {path} ({image.shape[1]}x{image.shape[0]})")
        try:
            frames[side] = analyse_frame(image, preset=args.preset)
        except ValueError as err:
            raise nio.InputError(f"{path}: {err}") from None
        lab = frames[side].labeling
        say(f"frame {side}: {lab.n} areas, {len(frames[side].strokes)} strokes, line width {lab.line_width:.1f} px")
    sha = {side: nio.file_sha256(p) for side, p in (("a", args.a), ("b", args.b))}
    corr, warnings = nio.read_corrections(out, sha_a=sha["a"], sha_b=sha["b"])
    for w in warnings:
        say(f"warning: {w}")
    fa, fb = frames["a"], frames["b"]
    constraints = _constraints_from(corr, fa.labeling.n, fb.labeling.n, say)
    if constraints.forced or constraints.forbidden or constraints.unmatched_a or constraints.unmatched_b:
        say(f"honouring {len(constraints.forced)} forced, {len(constraints.forbidden)} forbidden and "
            f"{len(constraints.unmatched_a) + len(constraints.unmatched_b)} no-match correction(s)")
    result = correspond(fa, fb, method=args.method, constraints=constraints, features=pair_of(fa, fb))
    m = result.matching
    say(f"matched {len(m.pairs)} area pairs ({m.n_a} areas in A, {m.n_b} in B) and {len(result.strokes.pairs)} stroke pairs")
    doc = nio.correspondence_document(
        frames={s: {"path": Path(p).resolve(), "sha256": sha[s]} for s, p in (("a", args.a), ("b", args.b))},
        labelings={"a": fa.labeling, "b": fb.labeling},
        strokes={"a": fa.strokes, "b": fb.strokes},
        correspondence=result,
        method=args.method,
        preset=args.preset,
    )
    pictures = {
        "areas.png": export.areas_figure(fa.labeling, fb.labeling, m),
        "strokes.png": export.strokes_figure(
            fa.labeling.labels.shape, fa.strokes, fb.labeling.labels.shape, fb.strokes, result.strokes
        ),
    }
    nio.write_match_outputs(out, doc, {"a": fa.labeling.labels, "b": fb.labeling.labels}, pictures)
    say(f"wrote {out / nio.CORRESPONDENCE}, labels_a.png, labels_b.png, areas.png, strokes.png")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``match`` command."""
    from ..label import PRESETS
    from ..match import DEFAULT_METHOD, METHODS

    m = sub.add_parser("match", help="closed-area and stroke correspondence of two keyframes")
    m.add_argument("a", help="keyframe A (PNG, JPEG, ...)")
    m.add_argument("b", help="keyframe B")
    m.add_argument("-o", "--out", required=True, help="output folder")
    m.add_argument("--method", choices=METHODS, default=DEFAULT_METHOD, help="matcher (default: %(default)s)")
    m.add_argument("--preset", choices=sorted(PRESETS), default="default", help="labeling constants (default: %(default)s)")
    m.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")
    m.set_defaults(func=cmd_match)
