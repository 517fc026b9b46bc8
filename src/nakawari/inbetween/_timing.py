"""Timing as animators think of it: how many inbetweens, their spacing, and exposure.

Times are fractions of the way from key A (t = 0) to key B (t = 1). ``frame_times``
turns a count or an explicit spacing list into the inbetweens' times; ``exposure``
turns drawings into a sequence of frames on ones or on twos.
"""

from __future__ import annotations

import numpy as np

__all__ = ["EASES", "ease", "exposure", "frame_times", "parse_spacing"]

#: Ease names. ``"in"`` starts slowly (inbetweens bunched near key A, like CSS
#: ``ease-in``), ``"out"`` ends slowly (bunched near key B), ``"in-out"`` does both.
EASES: tuple[str, ...] = ("none", "in", "out", "in-out")


def _check_ease(name: object) -> str:
    if not isinstance(name, str) or name not in EASES:
        raise ValueError(f"ease: expected one of {', '.join(EASES)}, got {name!r}")
    return name


def ease(t: np.ndarray | float, name: str) -> np.ndarray:
    """Apply an ease curve to times in [0, 1].

    ``"in"`` is ``t**2``, ``"out"`` is ``1 - (1 - t)**2``, ``"in-out"`` is the smoothstep
    ``3t**2 - 2t**3``; all keep 0 and 1 fixed.

    Examples
    --------
    >>> ease(np.array([0.0, 0.5, 1.0]), "in").tolist()
    [0.0, 0.25, 1.0]
    >>> ease(np.array([0.25]), "in-out").round(4).tolist()
    [0.1562]
    """
    name = _check_ease(name)
    x = np.asarray(t, dtype=np.float64)
    if name == "in":
        return x * x
    if name == "out":
        return 1.0 - (1.0 - x) ** 2
    if name == "in-out":
        return x * x * (3.0 - 2.0 * x)
    return x.copy()


def parse_spacing(text: str) -> tuple[float, ...]:
    """Parse a spacing list such as ``"0,0.1,0.3,0.7,0.9,1"``.

    Raises
    ------
    ValueError
        Naming ``spacing`` when an item is not a number.

    Examples
    --------
    >>> parse_spacing("0, 0.25,0.5 ,1")
    (0.0, 0.25, 0.5, 1.0)
    """
    items = [s.strip() for s in str(text).split(",")]
    out = []
    for s in items:
        try:
            out.append(float(s))
        except ValueError:
            raise ValueError(f"spacing: expected comma-separated numbers such as 0,0.25,0.5,1, got {text!r}") from None
    return tuple(out)


def frame_times(
    *,
    count: int | None = None,
    spacing: tuple[float, ...] | list[float] | None = None,
    ease_name: str = "none",
) -> np.ndarray:
    """Times of the inbetweens, strictly between 0 and 1, increasing.

    Parameters
    ----------
    count : int, optional
        Number of inbetweens; frame k (1-based) sits at ``ease(k / (count + 1))``.
    spacing : sequence of float, optional
        Explicit times, strictly increasing, in [0, 1]. 0 and 1 are the keys: they may be
        listed (as animators write a spacing chart) and are then dropped. Not combined
        with ``count`` or an ease.
    ease_name : str
        One of :data:`EASES`, applied to evenly spaced times.

    Returns
    -------
    (N,) float64

    Examples
    --------
    >>> frame_times(count=3).tolist()
    [0.25, 0.5, 0.75]
    >>> frame_times(spacing=(0, 0.1, 0.3, 0.7, 0.9, 1)).tolist()
    [0.1, 0.3, 0.7, 0.9]
    >>> frame_times(count=1, ease_name="in").tolist()
    [0.25]
    """
    ease_name = _check_ease(ease_name)
    if spacing is not None:
        if count is not None:
            raise ValueError(f"count: expected no count together with a spacing list, got count={count!r}")
        if ease_name != "none":
            raise ValueError(f"ease: expected 'none' with a spacing list (the list is the timing), got {ease_name!r}")
        values = np.asarray([float(v) for v in spacing], dtype=np.float64)
        if values.size == 0 or not np.all(np.isfinite(values)):
            raise ValueError(f"spacing: expected finite numbers in [0, 1], got {tuple(spacing)!r}")
        if values.min() < 0.0 or values.max() > 1.0:
            raise ValueError(f"spacing: expected values in [0, 1], got {tuple(values.tolist())!r}")
        if np.any(np.diff(values) <= 0):
            raise ValueError(f"spacing: expected strictly increasing values, got {tuple(values.tolist())!r}")
        inner = values[(values > 0.0) & (values < 1.0)]
        if inner.size == 0:
            raise ValueError(f"spacing: expected at least one time strictly between 0 and 1, got {tuple(values.tolist())!r}")
        return inner
    if count is None:
        count = 1
    if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or not 1 <= int(count) <= 999:
        raise ValueError(f"count: expected an int in 1..999, got {count!r}")
    n = int(count)
    return ease(np.arange(1, n + 1, dtype=np.float64) / (n + 1), ease_name)


def exposure(n_drawings: int, *, on: int = 1) -> np.ndarray:
    """Drawing index of each frame of a sequence shot on ones (``on=1``) or twos (``on=2``).

    Examples
    --------
    >>> exposure(3, on=2).tolist()
    [0, 0, 1, 1, 2, 2]
    """
    if isinstance(on, bool) or on not in (1, 2, 3, 4):
        raise ValueError(f"on: expected 1 (ones), 2 (twos), 3 or 4, got {on!r}")
    if isinstance(n_drawings, bool) or not isinstance(n_drawings, (int, np.integer)) or n_drawings < 1:
        raise ValueError(f"n_drawings: expected an int >= 1, got {n_drawings!r}")
    return np.repeat(np.arange(int(n_drawings)), on)
