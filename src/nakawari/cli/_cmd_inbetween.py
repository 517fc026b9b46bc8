"""``nakawari inbetween A B -o OUT``: inbetween frames, vector strokes and animations."""

from __future__ import annotations

import argparse
from pathlib import Path

from ._common import Progress, load_pair

__all__ = ["add_inbetween_arguments", "register"]

_DEFAULT_COUNT = 3


def _options(args: argparse.Namespace) -> dict:
    """Validate every option before anything is read or written (one-line errors)."""
    from .. import inbetween as ib
    from ..io import InputError
    from ..label import PRESETS
    from ..match import METHODS

    def choice(flag: str, value: str, allowed) -> str:
        if value not in allowed:
            raise InputError(f"{flag}: expected one of {', '.join(allowed)}, got {value!r}")
        return value

    opts = {
        "ease": choice("--ease", args.ease, ib.EASES),
        "interp": choice("--interp", args.interp, ib.INTERPS),
        "unmatched": choice("--unmatched", args.unmatched, ib.UNMATCHED),
        "render": choice("--render", args.render, ib.RENDERS),
        "method": choice("--method", args.method, METHODS),
        "preset": choice("--preset", args.preset, sorted(PRESETS)),
        "on": 2 if args.twos else 1,
    }
    try:
        opts["fps"] = float(args.fps)
    except ValueError:
        raise InputError(f"--fps: expected a number of frames per second, got {args.fps!r}") from None
    if not 1.0 <= opts["fps"] <= 120.0:
        raise InputError(f"--fps: expected 1..120, got {args.fps!r}")
    count = None
    if args.count is not None:
        try:
            count = int(args.count)
        except ValueError:
            raise InputError(f"-n: expected a whole number of inbetweens, got {args.count!r}") from None
    spacing = None
    try:
        if args.spacing is not None:
            spacing = ib.parse_spacing(args.spacing)
        if spacing is None and count is None:
            count = _DEFAULT_COUNT
        times = ib.frame_times(count=count, spacing=spacing, ease_name=opts["ease"])
    except ValueError as err:
        flag = {"count": "-n", "spacing": "--spacing", "ease": "--ease"}
        name, _, rest = str(err).partition(": ")
        raise InputError(f"{flag.get(name, name)}: {rest}") from None
    opts["times"] = times
    opts["spacing"] = spacing
    return opts


def cmd_inbetween(args: argparse.Namespace) -> int:
    from .. import io as nio
    from ..export import InbetweenOptions, inbetween_outputs
    from ..pipeline import correspond, pair_of

    opts = _options(args)
    say = Progress(args.quiet)
    out = Path(args.out)
    frames, keys, constraints = load_pair(args.a, args.b, out, preset=opts["preset"], same_size=True, say=say)
    fa, fb = frames["a"], frames["b"]
    result = correspond(fa, fb, method=opts["method"], constraints=constraints, features=pair_of(fa, fb))
    say(f"matched {len(result.matching.pairs)} area pairs and {len(result.strokes.pairs)} stroke pairs")
    options = InbetweenOptions(
        times=tuple(float(t) for t in opts["times"]),
        method=opts["method"],
        preset=opts["preset"],
        interp=opts["interp"],
        ease=opts["ease"],
        spacing=None if opts["spacing"] is None else tuple(opts["spacing"]),
        unmatched=opts["unmatched"],
        render=opts["render"],
        fps=opts["fps"],
        on=opts["on"],
    )
    files, manifest, plan = inbetween_outputs(fa, fb, result, keys=keys, options=options)
    nio.write_inbetween_outputs(out, files, manifest)
    n = len(options.times)
    say(f"wrote {n} inbetween(s) ({options.interp}), strokes_a/b.svg, animation.gif/.mp4/.svg and "
        f"{nio.INBETWEEN_MANIFEST} into {out}")  # fmt: skip
    say(f"unmatched strokes: {len(plan.unmatched_a)} of A fade out, {len(plan.unmatched_b)} of B fade in"
        if options.unmatched == "fade" else
        f"unmatched strokes: {len(plan.unmatched_a)} of A, {len(plan.unmatched_b)} of B ({options.unmatched})")  # fmt: skip
    return 0


def add_inbetween_arguments(p: argparse.ArgumentParser) -> None:
    """The inbetween options (-n, --spacing, --ease, --interp, --unmatched, --render,
    --method, --preset, --twos, --fps), shared with ``nakawari batch``; read them back with
    :func:`_options`."""
    from ..inbetween import DEFAULT_INTERP, DEFAULT_RENDER, EASES, INTERPS, RENDERS, UNMATCHED
    from ..label import PRESETS
    from ..match import DEFAULT_METHOD, METHODS

    p.add_argument("-n", dest="count", default=None, metavar="N",
                   help=f"number of inbetweens, frame k at t = k/(N+1) (default {_DEFAULT_COUNT})")
    p.add_argument("--spacing", default=None, metavar="LIST",
                   help="explicit times instead of -n, e.g. 0,0.1,0.3,0.7,0.9,1 (0 and 1 are the keys)")
    p.add_argument("--ease", default="none", metavar="|".join(EASES),
                   help="in: slow start (bunched near A), out: slow end, in-out: both (default %(default)s)")
    p.add_argument("--interp", default=DEFAULT_INTERP, metavar="|".join(INTERPS),
                   help="motion: strokes follow their areas on arcs; linear: straight blend (default %(default)s)")
    p.add_argument("--unmatched", default="fade", metavar="|".join(UNMATCHED),
                   help="unmatched strokes fade in/out, hold until the middle, or hide (default %(default)s)")
    p.add_argument("--render", default=DEFAULT_RENDER, metavar="|".join(RENDERS),
                   help="PNG frames: strokes drawn anew, or warp: the keys' pixels moved along them "
                   "(default %(default)s)")
    p.add_argument("--method", default=DEFAULT_METHOD, metavar="|".join(METHODS), help="matcher (default %(default)s)")
    p.add_argument("--preset", default="default", metavar="|".join(sorted(PRESETS)),
                   help="labeling constants (default %(default)s)")
    p.add_argument("--twos", action="store_true", help="animations on twos (each drawing held two frames)")
    p.add_argument("--fps", default="24", help="frame rate of the animations (default %(default)s)")


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``inbetween`` command."""
    p = sub.add_parser(
        "inbetween",
        help="inbetween frames, vector strokes and animations of two keyframes",
        description="Match two keyframes (honouring corrections saved in OUT/correspondence.json) and write "
        "inbetween_NN.png/.svg, strokes_a/b.svg, animation.gif/.mp4/.svg and inbetween.json into OUT.",
    )
    p.add_argument("a", help="keyframe A (PNG, JPEG, ...)")
    p.add_argument("b", help="keyframe B, the same size")
    p.add_argument("-o", "--out", required=True, help="output folder")
    add_inbetween_arguments(p)
    p.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")
    p.set_defaults(func=cmd_inbetween)  # fmt: skip
