"""``nakawari match A B -o OUT``: closed-area and stroke correspondence of two keyframes."""

from __future__ import annotations

import argparse
from pathlib import Path

from ._common import Progress, load_pair

__all__ = ["register"]


def cmd_match(args: argparse.Namespace) -> int:
    from .. import io as nio
    from ..export import match_outputs
    from ..pipeline import correspond, pair_of

    say = Progress(args.quiet)
    out = Path(args.out)
    frames, keys, constraints = load_pair(args.a, args.b, out, preset=args.preset, same_size=False, say=say)
    fa, fb = frames["a"], frames["b"]
    result = correspond(fa, fb, method=args.method, constraints=constraints, features=pair_of(fa, fb))
    m = result.matching
    say(f"matched {len(m.pairs)} area pairs ({m.n_a} areas in A, {m.n_b} in B) and {len(result.strokes.pairs)} stroke pairs")
    doc, labels, pictures = match_outputs(fa, fb, result, keys=keys, method=args.method, preset=args.preset)
    nio.write_match_outputs(out, doc, labels, pictures)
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
