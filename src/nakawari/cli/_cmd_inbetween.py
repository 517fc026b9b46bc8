"""``nakawari inbetween A B -o OUT``: inbetween frames, vector strokes and animations."""

from __future__ import annotations

import argparse
from pathlib import Path

from ._common import Progress

__all__ = ["register"]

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
    from .. import inbetween as ib
    from .. import io as nio
    from ..export._animation import encode_gif, encode_mp4
    from ..export._svg import COORDINATES_NOTE, animated_svg, frame_svg
    from ..io._inbetween import INBETWEEN_MANIFEST, write_inbetween_outputs
    from ..match import Constraints
    from ..pipeline import analyse_frame, correspond, pair_of

    opts = _options(args)
    say = Progress(args.quiet)
    out = Path(args.out)
    images, frames = {}, {}
    for side, path in (("a", args.a), ("b", args.b)):
        images[side] = nio.read_image(path)
    if images["a"].shape != images["b"].shape:
        ha, wa = images["a"].shape[:2]
        hb, wb = images["b"].shape[:2]
        raise nio.InputError(f"{args.b}: expected the size of {args.a} ({wa}x{ha}), got {wb}x{hb}")
    for side, path in (("a", args.a), ("b", args.b)):
        try:
            frames[side] = analyse_frame(images[side], preset=opts["preset"])
        except ValueError as err:
            raise nio.InputError(f"{path}: {err}") from None
        lab = frames[side].labeling
        say(f"frame {side}: {path}: {lab.n} areas, {len(frames[side].strokes)} strokes")
    fa, fb = frames["a"], frames["b"]
    sha = {side: nio.file_sha256(p) for side, p in (("a", args.a), ("b", args.b))}
    corr, warnings = nio.read_corrections(out, sha_a=sha["a"], sha_b=sha["b"])
    for w in warnings:
        say(f"warning: {w}")
    constraints, dropped = Constraints.from_corrections(corr, fa.labeling.n, fb.labeling.n)
    for w in dropped:
        say(f"warning: {w}")
    if constraints.forced or constraints.forbidden or constraints.unmatched_a or constraints.unmatched_b:
        say(f"honouring the corrections saved in {out / nio.CORRESPONDENCE}")
    result = correspond(fa, fb, method=opts["method"], constraints=constraints, features=pair_of(fa, fb))
    say(f"matched {len(result.matching.pairs)} area pairs and {len(result.strokes.pairs)} stroke pairs")
    plan = ib.plan_inbetween(fa, fb, result, interp=opts["interp"])
    times = opts["times"]
    drawn = ib.inbetween_frames(
        plan, times, unmatched=opts["unmatched"], render=opts["render"], keys=(images["a"], images["b"])
    )
    key_a = ib.interpolate(plan, 0.0)
    key_b = ib.interpolate(plan, 1.0)
    say(f"interpolated {len(times)} inbetween(s) ({opts['interp']}) of {len(plan.tracks)} strokes")
    ids = {tr.id: (tr.stroke_a, tr.stroke_b) for tr in plan.tracks}
    width = max(2, len(str(len(times))))
    files: dict[str, bytes | str] = {}
    frame_rows = []
    for k, (t, (strokes, image)) in enumerate(zip(times.tolist(), drawn), start=1):
        stem = f"inbetween_{k:0{width}d}"
        files[f"{stem}.png"] = nio.encode_png(image)
        files[f"{stem}.svg"] = frame_svg(strokes, title=f"{stem} t={t:.4f}", stroke_ids=ids)
        frame_rows.append({"png": f"{stem}.png", "svg": f"{stem}.svg", "t": round(t, 6)})
    files["strokes_a.svg"] = frame_svg(key_a, title="key A strokes", stroke_ids=ids)
    files["strokes_b.svg"] = frame_svg(key_b, title="key B strokes", stroke_ids=ids)
    drawings = [images["a"], *[im for _, im in drawn], images["b"]]
    hold = 1.0 / opts["fps"] * opts["on"]
    files["animation.gif"] = encode_gif(drawings, durations_ms=[1000.0 * hold] * len(drawings))
    sequence = ib.exposure(len(drawings), on=opts["on"])
    files["animation.mp4"] = encode_mp4([drawings[i] for i in sequence.tolist()], fps=opts["fps"])
    files["animation.svg"] = animated_svg(
        [key_a, *[s for s, _ in drawn], key_b], [hold] * len(drawings), title="nakawari inbetween"
    )
    proximity = [[tr.stroke_a, tr.stroke_b] for tr in plan.tracks if tr.source == "proximity"]
    manifest = {
        "format": "nakawari.inbetween",
        "version": 1,
        "coordinates": "SVG paths: " + COORDINATES_NOTE,
        "keys": {s: {"path": str(Path(p).resolve()), "sha256": sha[s]} for s, p in (("a", args.a), ("b", args.b))},
        "size": {"width": int(images["a"].shape[1]), "height": int(images["a"].shape[0])},
        "method": opts["method"],
        "preset": opts["preset"],
        "interp": opts["interp"],
        "ease": opts["ease"],
        "spacing": None if opts["spacing"] is None else list(opts["spacing"]),
        "unmatched_mode": opts["unmatched"],
        "render": opts["render"],
        "fps": opts["fps"],
        "on": opts["on"],
        "frames": frame_rows,
        "sequence": ["key_a" if i == 0 else "key_b" if i == len(drawings) - 1 else frame_rows[i - 1]["png"]
                     for i in sequence.tolist()],
        "stroke_pairs": len(result.strokes.pairs),
        "proximity_pairs": proximity,
        "unmatched": {"a": list(plan.unmatched_a), "b": list(plan.unmatched_b)},
    }  # fmt: skip
    write_inbetween_outputs(out, files, manifest)
    say(f"wrote {len(times)} inbetween(s), strokes_a/b.svg, animation.gif/.mp4/.svg and {INBETWEEN_MANIFEST} into {out}")
    say(f"unmatched strokes: {len(plan.unmatched_a)} of A fade out, {len(plan.unmatched_b)} of B fade in"
        if opts["unmatched"] == "fade" else
        f"unmatched strokes: {len(plan.unmatched_a)} of A, {len(plan.unmatched_b)} of B ({opts['unmatched']})")  # fmt: skip
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``inbetween`` command."""
    from ..inbetween import DEFAULT_INTERP, EASES, INTERPS, RENDERS, UNMATCHED
    from ..label import PRESETS
    from ..match import DEFAULT_METHOD, METHODS

    p = sub.add_parser(
        "inbetween",
        help="inbetween frames, vector strokes and animations of two keyframes",
        description="Match two keyframes (honouring corrections saved in OUT/correspondence.json) and write "
        "inbetween_NN.png/.svg, strokes_a/b.svg, animation.gif/.mp4/.svg and inbetween.json into OUT.",
    )
    p.add_argument("a", help="keyframe A (PNG, JPEG, ...)")
    p.add_argument("b", help="keyframe B, the same size")
    p.add_argument("-o", "--out", required=True, help="output folder")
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
    p.add_argument("--render", default=RENDERS[0], metavar="|".join(RENDERS),
                   help="PNG frames: strokes drawn anew, or warp: the keys' pixels moved along them "
                   "(default %(default)s)")
    p.add_argument("--method", default=DEFAULT_METHOD, metavar="|".join(METHODS), help="matcher (default %(default)s)")
    p.add_argument("--preset", default="default", metavar="|".join(sorted(PRESETS)),
                   help="labeling constants (default %(default)s)")
    p.add_argument("--twos", action="store_true", help="animations on twos (each drawing held two frames)")
    p.add_argument("--fps", default="24", help="frame rate of the animations (default %(default)s)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")
    p.set_defaults(func=cmd_inbetween)  # fmt: skip
