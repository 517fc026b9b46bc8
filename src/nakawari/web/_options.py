"""Options of the correction UI: saved view settings and inbetween preview options."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from .. import inbetween as ib

__all__ = ["MAX_PREVIEW", "VIEW_DEFAULTS", "check_view", "preview_times"]

#: Most inbetweens a preview or an export makes.
MAX_PREVIEW = 48
#: View settings saved in ui_state.json, with their defaults.
VIEW_DEFAULTS: dict[str, Any] = {
    "mode": "areas", "count": 3, "spacing": "", "onion": False, "ease": "none", "interp": ib.DEFAULT_INTERP,
    "unmatched": "fade", "fps": 8,
}
_VIEW_MODES = ("areas", "strokes")


def check_view(view: object, *, strict: bool) -> dict[str, Any]:
    """The valid view settings in ``view``; with ``strict``, ValueError for any other key or value.

    >>> check_view({"mode": "strokes", "zoom": 3}, strict=False)
    {'mode': 'strokes'}
    """
    out: dict[str, Any] = {}
    if not isinstance(view, dict):
        if strict:
            raise ValueError(f"view: expected an object, got {type(view).__name__}")
        return out
    checks: dict[str, tuple[Callable[[Any], bool], str]] = {
        "mode": (lambda v: v in _VIEW_MODES, f"one of {', '.join(_VIEW_MODES)}"),
        "count": (lambda v: isinstance(v, int) and not isinstance(v, bool) and 1 <= v <= MAX_PREVIEW,
                  f"an int in 1..{MAX_PREVIEW}"),
        "spacing": (lambda v: isinstance(v, str) and len(v) <= 400, "a string of at most 400 characters"),
        "onion": (lambda v: isinstance(v, bool), "true or false"),
        "ease": (lambda v: v in ib.EASES, f"one of {', '.join(ib.EASES)}"),
        "interp": (lambda v: v in ib.INTERPS, f"one of {', '.join(ib.INTERPS)}"),
        "unmatched": (lambda v: v in ib.UNMATCHED, f"one of {', '.join(ib.UNMATCHED)}"),
        "fps": (lambda v: isinstance(v, int) and not isinstance(v, bool) and 1 <= v <= 60, "an int in 1..60"),
    }
    for key, value in view.items():
        if key not in checks:
            if strict:
                raise ValueError(f"view: expected keys {', '.join(sorted(checks))}, got {key!r}")
            continue
        ok, what = checks[key]
        if not ok(value):
            if strict:
                raise ValueError(f"view.{key}: expected {what}, got {value!r}")
            continue
        out[key] = value
    return out


def preview_times(
    *, count: int | None, spacing: str | None, ease: str, interp: str, unmatched: str
) -> np.ndarray:
    """Check the options of a preview or an export; return the inbetweens' times (keys excluded).

    >>> preview_times(count=3, spacing=None, ease="none", interp="linear", unmatched="fade").tolist()
    [0.25, 0.5, 0.75]
    """
    for name, value, allowed in (("ease", ease, ib.EASES), ("interp", interp, ib.INTERPS),
                                 ("unmatched", unmatched, ib.UNMATCHED)):
        if value not in allowed:
            raise ValueError(f"{name}: expected one of {', '.join(allowed)}, got {value!r}")
    if count is not None and (isinstance(count, bool) or not isinstance(count, int) or not 1 <= count <= MAX_PREVIEW):
        raise ValueError(f"count: expected an int in 1..{MAX_PREVIEW}, got {count!r}")
    if spacing is not None and (not isinstance(spacing, str) or len(spacing) > 400):
        raise ValueError(f"spacing: expected a list such as 0,0.25,0.5,1 of at most 400 characters, got {spacing!r:.60}")
    values = ib.parse_spacing(spacing) if spacing else None
    if values is not None and len(values) > MAX_PREVIEW + 2:
        raise ValueError(f"spacing: expected at most {MAX_PREVIEW} inbetweens, got {len(values)} times")
    return ib.frame_times(count=None if values else (3 if count is None else count), spacing=values, ease_name=ease)
