"""Shared pieces of the command-line layer."""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from pathlib import Path

__all__ = ["EXIT_BAD_INPUT", "Progress", "load_pair"]

EXIT_BAD_INPUT = 2


class Progress:
    """Stage-by-stage progress on stderr (silent with ``--quiet``)."""

    def __init__(self, quiet: bool) -> None:
        self.quiet = quiet
        self.t0 = time.perf_counter()

    def __call__(self, message: str) -> None:
        if not self.quiet:
            print(f"[{time.perf_counter() - self.t0:6.2f}s] {message}", file=sys.stderr, flush=True)


def load_pair(
    a: str | Path,
    b: str | Path,
    out: str | Path,
    *,
    preset: str,
    same_size: bool,
    say: Callable[[str], None],
):
    """Read and analyse two keyframes and the corrections saved in ``out``.

    The front end shared by ``match``, ``inbetween`` and ``batch``. Bad input raises
    :class:`nakawari.io.InputError` naming the file, before anything is written.

    Returns
    -------
    frames : dict of Frame
        ``{"a": ..., "b": ...}``.
    keys : dict
        ``{side: {"path": absolute path, "sha256": hex}}``.
    constraints : Constraints
        The saved corrections that still apply.
    """
    from .. import io as nio
    from ..match import Constraints
    from ..pipeline import analyse_frame

    paths = {"a": Path(a), "b": Path(b)}
    images = {side: nio.read_image(p) for side, p in paths.items()}
    if same_size and images["a"].shape != images["b"].shape:
        ha, wa = images["a"].shape[:2]
        hb, wb = images["b"].shape[:2]
        raise nio.InputError(f"{b}: expected the size of {a} ({wa}x{ha}), got {wb}x{hb}")
    frames = {}
    for side, path in paths.items():
        h, w = images[side].shape[:2]
        try:
            frames[side] = analyse_frame(images[side], preset=preset)
        except ValueError as err:
            raise nio.InputError(f"{path}: {err}") from None
        lab = frames[side].labeling
        say(f"frame {side}: {path} ({w}x{h}): {lab.n} areas, {len(frames[side].strokes)} strokes, "
            f"line width {lab.line_width:.1f} px")  # fmt: skip
    sha = {side: nio.file_sha256(p) for side, p in paths.items()}
    keys = {side: {"path": paths[side].resolve(), "sha256": sha[side]} for side in paths}
    corr, warnings = nio.read_corrections(out, sha_a=sha["a"], sha_b=sha["b"])
    constraints, dropped = Constraints.from_corrections(corr, frames["a"].labeling.n, frames["b"].labeling.n)
    for w in warnings + dropped:
        say(f"warning: {w}")
    if constraints.forced or constraints.forbidden or constraints.unmatched_a or constraints.unmatched_b:
        say(f"honouring {len(constraints.forced)} forced, {len(constraints.forbidden)} forbidden and "
            f"{len(constraints.unmatched_a) + len(constraints.unmatched_b)} no-match correction(s) "
            f"saved in {Path(out) / nio.CORRESPONDENCE}")  # fmt: skip
    return frames, keys, constraints
