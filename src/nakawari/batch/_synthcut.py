"""A synthetic cut for the batch's tests, benchmark and demo: one character, many poses.

``nakawari.synth`` makes keyframe *pairs*; a cut needs a run of poses of one character.
This poses the character of :func:`nakawari.synth.generate_case` at the evenly spaced
steps between its poses A and B and renders each like the case's frames (clean line art,
no degradations). It leans on private parts of ``nakawari.synth`` and belongs there.
"""

from __future__ import annotations

import numpy as np

__all__ = ["synthetic_cut"]


def synthetic_cut(count: int, *, seed: int, kind: str = "cb", size: tuple[int, int] = (720, 960)) -> tuple[np.ndarray, ...]:
    """``count`` keyframes (RGB uint8) of one character moving from pose A to pose B.

    Parameters
    ----------
    count : int
        Number of keyframes, at least 2.
    seed : int
        Seed of the character and its two poses, as in :func:`nakawari.synth.generate_case`.
    kind : {"ca", "cb"}
        Small or large motion from the first keyframe to the last.
    size : (int, int)
        ``(height, width)`` in px.

    Examples
    --------
    >>> frames = synthetic_cut(3, seed=1, size=(96, 128))
    >>> len(frames), frames[0].shape, frames[0].dtype.name
    (3, (96, 128, 3), 'uint8')
    """
    from ..synth import _case as sc
    from ..synth import _character as ch
    from ..synth import _render as r
    from ..synth._types import check_seed, check_size

    if isinstance(count, bool) or not isinstance(count, int) or count < 2:
        raise ValueError(f"count: expected an int >= 2, got {count!r}")
    if kind not in ("ca", "cb"):
        raise ValueError(f"kind: expected 'ca' or 'cb', got {kind!r}")
    seed, size = check_seed(seed), check_size(size)
    h, w = size
    width = max(1.5, 3.0 * min(h, w * 0.75) / 720.0)  # as generate_case's default line width
    unit = 0.8 * min(h, 1.25 * w) / 1.1
    char = ch.build_character(sc.stream(seed, kind, 0), unit)
    pose_a, pose_b, behind, _ = ch.sample_pose_pair(kind, sc.stream(seed, kind, 1), char, size)
    names = ["line", *ch.BASE_PART_NAMES]
    ids = {n: i for i, n in enumerate(names)}
    none = np.zeros(len(names), dtype=np.int64)
    camera = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    order = ch.depth_order(behind)
    frames = []
    for k in range(count):
        pose = ch.interpolate_pose(pose_a, pose_b, k / (count - 1))
        items = sc._items(char, pose, camera, order, ids, {})
        rgb, _ = sc.render_frame(
            r.paint(items, size, 2), r.paint(items, size, 1), 2, width, none, none,
            width_mult=None, gaps=None, scan=None, jpeg_quality=None,
        )  # fmt: skip
        frames.append(rgb)
    return tuple(frames)
