"""``nakawari synth OUT --kind cb --seed 3``: write a synthetic keyframe pair with its truth."""

from __future__ import annotations

import argparse
from pathlib import Path

from ._common import Progress

__all__ = ["parse_list", "parse_size", "register"]


def parse_list(text: str, allowed: tuple[str, ...], option: str) -> tuple[str, ...]:
    """Split a comma list and check every name against ``allowed`` (InputError otherwise)."""
    from ..io import InputError

    names = tuple(n.strip() for n in text.split(",") if n.strip())
    for n in names:
        if n not in allowed:
            raise InputError(f"{option}: unknown name {n!r}, expected names from {', '.join(allowed)}")
    if len(set(names)) != len(names):
        raise InputError(f"{option}: a name is given twice in {text!r}")
    return names


def parse_size(text: str) -> tuple[int, int]:
    """``"HxW"`` (height x width, px) as ``(height, width)``."""
    from ..io import InputError

    parts = text.lower().split("x")
    if len(parts) != 2 or not all(p.strip().isdigit() for p in parts):
        raise InputError(f"--size: expected HEIGHTxWIDTH in px such as 720x960, got {text!r}")
    return int(parts[0]), int(parts[1])


def cmd_synth(args: argparse.Namespace) -> int:
    from .. import synth
    from ..io import InputError
    from ..io._synth import write_case

    say = Progress(args.quiet)
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise InputError(f"{out}: exists and is not a folder")
    degradations = parse_list(args.degrade, synth.DEGRADATIONS, "--degrade") if args.degrade else ()
    size = parse_size(args.size)
    try:
        case = synth.generate_case(
            args.kind, seed=args.seed, size=size, degradations=degradations, line_width=args.line_width
        )
    except ValueError as err:
        raise InputError(f"synth: {err}") from None
    say(f"{case!r}")
    write_case(case, out)
    say(f"wrote {out}: a.png, b.png, middle.png, parts_a.png, parts_b.png, parts_middle.png, truth.json")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``synth`` command."""
    from ..synth import DEGRADATIONS, KINDS

    p = sub.add_parser(
        "synth",
        help="write a synthetic keyframe pair with exact ground truth",
        description="Generate a seeded synthetic keyframe pair (A, B, the true middle frame, "
        "part-id maps and truth.json) into OUT.",
    )
    p.add_argument("out", help="output folder (created if missing)")
    p.add_argument("--kind", choices=KINDS, default=KINDS[0], help="kind of cut (default: %(default)s)")
    p.add_argument("--seed", type=int, default=0, help="non-negative seed (default: %(default)s)")
    p.add_argument(
        "--degrade", default="", metavar="NAMES", help=f"comma list of degradations: {','.join(DEGRADATIONS)}"
    )
    p.add_argument("--size", default="720x960", metavar="HxW", help="frame size (default: %(default)s)")
    p.add_argument("--line-width", type=float, default=None, help="line width in px (default: scaled to the size)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")
    p.set_defaults(func=cmd_synth)
