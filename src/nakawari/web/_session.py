"""The in-memory state of a correction session (pure logic, no HTTP, no disk).

A :class:`Session` holds two analysed frames and their pair features, computed once, and
the user's corrections with an undo/redo history. Every edit builds new
:class:`~nakawari.match.Constraints` and re-solves with
:func:`nakawari.pipeline.correspond` on the precomputed features. Edits are serialised by
a lock; each one bumps :attr:`Session.version` and calls the ``save`` callback (under the
lock) so the project folder follows every change. If ``save`` raises, the edit is undone
in memory and the error propagates: memory never runs ahead of the disk.

Confidence of a pair
--------------------
Matcher scores have no fixed scale, so a pair is judged against the other automatic pairs
of the same solve: ``confidence = min(1, s / m)`` with ``m`` the median score of the
automatic pairs. A pair below :data:`LOW_CONFIDENCE` (a score under 3/4 of the median) is
flagged *low*. A pair forced by the user has confidence 1.
"""

from __future__ import annotations

import json
import threading
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import inbetween as ib
from ..export import pair_colours
from ..match import METHODS, Constraints
from ..pipeline import Correspondence, Frame, correspond, pair_of
from ._options import MAX_PREVIEW, VIEW_DEFAULTS, check_view, preview_times

__all__ = ["Conflict", "Edit", "LOW_CONFIDENCE", "Session", "constraints_dict"]

#: A pair scoring below this fraction of the median automatic score is flagged low-confidence.
LOW_CONFIDENCE = 0.75


class Conflict(Exception):
    """The request does not fit the current state (stale version, nothing to undo)."""


@dataclass(frozen=True)
class Edit:
    """One entry of the undo history: what the user did and the corrections after it."""

    action: dict[str, Any]
    corrections: Constraints


def constraints_dict(c: Constraints) -> dict[str, list]:
    """Constraints as the ``corrections`` object of correspondence.json.

    >>> constraints_dict(Constraints(forced=((1, 2),), unmatched_b=(3,)))
    {'forced': [[1, 2]], 'forbidden': [], 'unmatched_a': [], 'unmatched_b': [3]}
    """
    return {
        "forced": [[int(a), int(b)] for a, b in c.forced],
        "forbidden": [[int(a), int(b)] for a, b in c.forbidden],
        "unmatched_a": [int(k) for k in c.unmatched_a],
        "unmatched_b": [int(k) for k in c.unmatched_b],
    }


def _canon(c: Constraints) -> Constraints:
    return Constraints(
        forced=tuple(sorted(set(c.forced))),
        forbidden=tuple(sorted(set(c.forbidden))),
        unmatched_a=tuple(sorted(set(c.unmatched_a))),
        unmatched_b=tuple(sorted(set(c.unmatched_b))),
    )


def _n_items(c: dict[str, list] | Constraints) -> int:
    d = constraints_dict(c) if isinstance(c, Constraints) else c
    return sum(len(v) for v in d.values())


def _hex(rgb: np.ndarray) -> str:
    return "#" + "".join(f"{int(v):02x}" for v in rgb)


def _label(action: dict[str, Any]) -> str:
    op, g = action.get("op"), lambda k: action.get(k, "?")
    if op == "pair":
        return f"pair A {g('a')} with B {g('b')}"
    if op == "unpair":
        return f"unpair A {g('a')} and B {g('b')}"
    if op == "no_match":
        return f"no match for {str(g('side')).upper()} {g('id')}"
    if op == "clear":
        return f"back to automatic: {str(g('side')).upper()} {g('id')}"
    if op == "reset":
        return "reset to automatic"
    return f"edit {op!r}"


class Session:
    """Corrections of one keyframe pair, with undo/redo, re-solved after every edit.

    Parameters
    ----------
    fa, fb : Frame
        The analysed keyframes (:func:`nakawari.pipeline.analyse_frame`).
    frames : dict
        ``{"a": {"path": str, "sha256": str}, "b": {...}}`` of the keyframe files now.
    method, preset : str
        Matcher (a name in :data:`nakawari.match.METHODS`) and labeling preset used.
    corrections : dict, optional
        The ``corrections`` saved in correspondence.json (the source of truth).
    saved_frames : dict, optional
        The ``frames`` saved in correspondence.json, to detect changed keyframes.
    saved_state : dict, optional
        The UI state read by :func:`nakawari.io._ui.read_ui_state`.
    saved_preset : str, optional
        The preset saved in correspondence.json; another preset means other area ids.
    save : callable, optional
        Called with the session, under the lock, after every change.
    """

    def __init__(
        self,
        fa: Frame,
        fb: Frame,
        *,
        frames: dict[str, dict[str, str]],
        method: str,
        preset: str,
        corrections: dict[str, list] | None = None,
        saved_frames: dict[str, dict[str, Any]] | None = None,
        saved_state: dict[str, Any] | None = None,
        saved_preset: str | None = None,
        save: Callable[[Session], None] | None = None,
    ) -> None:
        if method not in METHODS:
            raise ValueError(f"method: expected one of {', '.join(METHODS)}, got {method!r}")
        self.fa, self.fb = fa, fb
        self.frames = {s: {"path": str(frames[s]["path"]), "sha256": str(frames[s]["sha256"])} for s in ("a", "b")}
        self.method, self.preset = method, preset
        self.features = pair_of(fa, fb)
        self.n_a, self.n_b = fa.labeling.n, fb.labeling.n
        self._save = save
        self.lock = threading.RLock()
        self._lock = self.lock
        self._plan: tuple[Any, str, Any] | None = None  # (result, interp, plan) of the last preview
        self.warnings: list[str] = []
        self.view = dict(VIEW_DEFAULTS)
        self._restore(corrections, saved_frames or {}, saved_state, saved_preset)
        self._result = self._solve(self.constraints)

    # -- opening --------------------------------------------------------------------

    def _sanitise(self, corr: dict[str, list]) -> Constraints:
        full = {k: corr.get(k, []) for k in ("forced", "forbidden", "unmatched_a", "unmatched_b")}
        return Constraints.from_corrections(full, self.n_a, self.n_b)[0]

    def _restore(
        self, corr: dict[str, list] | None, saved_frames: dict, saved_state: dict | None, saved_preset: str | None
    ) -> None:
        corr = corr or {"forced": [], "forbidden": [], "unmatched_a": [], "unmatched_b": []}
        self.base = self._sanitise(corr)
        self.history: list[Edit] = []
        self.position = 0
        self.version = 0
        changed = [s for s in ("a", "b") if saved_frames.get(s, {}).get("sha256") not in (None, self.frames[s]["sha256"])]
        if saved_state is not None:
            self.version = int(saved_state["version"])
            self.view.update(check_view(saved_state.get("view", {}), strict=False))
        reasons = [f"keyframe {s.upper()} ({self.frames[s]['path']}) changed since the project was saved" for s in changed]
        if saved_preset is not None and saved_preset != self.preset:
            reasons.append(f"the labeling preset changed from {saved_preset!r} to {self.preset!r}")
        if reasons:
            kept, total = _n_items(self.base), sum(len(v) for v in corr.values())
            self.warnings.append(
                f"{'; '.join(reasons)}: kept {kept} of {total} correction(s) that still refer to "
                "existing areas; the undo history was cleared"
            )
            self.version += 1
            return
        if saved_state is None:
            return
        history = [Edit(e["action"], self._sanitise(e["corrections"])) for e in saved_state["history"]]
        base = self._sanitise(saved_state["base"])
        snapshots = [base] + [e.corrections for e in history]
        pos = int(saved_state["position"])
        if snapshots[pos] != self.base:
            same = [k for k, s in enumerate(snapshots) if s == self.base]
            if not same:
                self.warnings.append(
                    "ui_state.json does not match the corrections in correspondence.json; "
                    "kept the corrections and restarted the undo history from them"
                )
                self.version += 1
                return
            pos = same[-1]
        self.base, self.history, self.position = base, history, pos

    # -- reading --------------------------------------------------------------------

    @property
    def constraints(self) -> Constraints:
        """The corrections in force."""
        return self.history[self.position - 1].corrections if self.position else self.base

    @property
    def result(self) -> Correspondence:
        """The current correspondence."""
        return self._result

    def _solve(self, c: Constraints) -> Correspondence:
        return correspond(self.fa, self.fb, method=self.method, constraints=c, features=self.features)

    def n_corrections(self) -> int:
        """User decisions in force: forced pairs, "no match" marks, and forbidden pairs
        that are not implied by a forced pair or a mark on one of their areas."""
        c = self.constraints
        fa = {a for a, _ in c.forced} | set(c.unmatched_a)
        fb = {b for _, b in c.forced} | set(c.unmatched_b)
        alone = [p for p in c.forbidden if p[0] not in fa and p[1] not in fb]
        return len(c.forced) + len(c.unmatched_a) + len(c.unmatched_b) + len(alone)

    def state(self) -> dict[str, Any]:
        """Everything that changes with an edit, as JSON-ready data."""
        with self._lock:
            m = self._result.matching
            auto = m.scores[~m.user]
            median = float(np.median(auto)) if len(auto) else 1.0
            pairs = []
            for (a, b), s, u in zip(m.pairs.tolist(), m.scores.tolist(), m.user.tolist()):
                conf = 1.0 if u else (min(1.0, s / median) if median > 0 and s > 0 else 0.0)
                pairs.append({"a": a, "b": b, "score": round(s, 4), "confidence": round(conf, 3),
                              "low": (not u) and conf < LOW_CONFIDENCE, "user": bool(u)})
            matched_a, matched_b = set(m.pairs[:, 0].tolist()), set(m.pairs[:, 1].tolist())
            return {
                "version": self.version,
                "method": self.method,
                "methods": list(METHODS),
                "preset": self.preset,
                "pairs": pairs,
                "unmatched": {
                    "a": [k for k in range(1, self.n_a + 1) if k not in matched_a],
                    "b": [k for k in range(1, self.n_b + 1) if k not in matched_b],
                },
                "corrections": constraints_dict(self.constraints),
                "n_corrections": self.n_corrections(),
                "history": {
                    "position": self.position,
                    "length": len(self.history),
                    "undo": _label(self.history[self.position - 1].action) if self.position else None,
                    "redo": _label(self.history[self.position].action) if self.position < len(self.history) else None,
                },
                "stroke_pairs": self._result.strokes.pairs.tolist(),
                "warnings": list(self.warnings),
                "view": dict(self.view),
                "solve": self.solve_key(),
            }

    def meta(self) -> dict[str, Any]:
        """What never changes during the session: frames, regions, strokes, palettes."""
        out: dict[str, Any] = {"frames": {}, "regions": {}, "strokes": {}, "low_confidence": LOW_CONFIDENCE}
        for side, f in (("a", self.fa), ("b", self.fb)):
            lab = f.labeling
            h, w = lab.labels.shape
            out["frames"][side] = {**self.frames[side], "width": int(w), "height": int(h),
                                   "n_areas": lab.n, "background": int(lab.background)}
            out["regions"][side] = [
                {"id": r.id, "area": int(r.area), "centroid": [round(float(r.centroid[0]), 1), round(float(r.centroid[1]), 1)],
                 "is_background": bool(r.is_background)}
                for r in lab.regions
            ]
            out["strokes"][side] = [
                {"id": s.id, "regions": [int(s.regions[0]), int(s.regions[1])],
                 "points": np.round(s.points, 1).tolist(), "width": round(float(np.mean(s.widths)), 2) if len(s.widths) else 1.0}
                for s in f.strokes
            ]
        out["inbetween"] = {"eases": list(ib.EASES), "interps": list(ib.INTERPS), "unmatched": list(ib.UNMATCHED),
                            "max": MAX_PREVIEW, "same_size": self.fa.image.shape == self.fb.image.shape}
        out["palette"] = {
            "areas": [_hex(c) for c in pair_colours(self.n_a)],
            "strokes": [_hex(c) for c in pair_colours(max((s.id for s in self.fa.strokes), default=0))],
        }
        return out

    def ui_state(self) -> dict[str, Any]:
        """The content of ui_state.json (see :func:`nakawari.io._ui.save_ui_project`)."""
        with self._lock:
            return {
                "version": self.version,
                "frames": {s: dict(self.frames[s]) for s in ("a", "b")},
                "method": self.method,
                "preset": self.preset,
                "view": dict(self.view),
                "base": constraints_dict(self.base),
                "position": self.position,
                "history": [{"action": e.action, "corrections": constraints_dict(e.corrections)} for e in self.history],
            }

    def solve_key(self) -> str:
        """Identifies what the correspondence depends on: the matcher and the corrections."""
        with self._lock:
            return json.dumps([self.method, constraints_dict(_canon(self.constraints))], separators=(",", ":"))

    def preview(
        self,
        *,
        count: int | None = None,
        spacing: str | None = None,
        ease: str = "none",
        interp: str = ib.DEFAULT_INTERP,
        unmatched: str = "fade",
    ) -> dict[str, Any]:
        """Key A, the inbetweens and key B of the current correspondence, in memory.

        ``count`` inbetweens (default 3) or an explicit ``spacing`` list such as
        ``"0,0.25,0.5,1"``, with :mod:`nakawari.inbetween`'s ease, interpolation and
        unmatched-stroke options. Returns ``version``, ``times`` (keys included: 0 ... 1)
        ``images`` ((H, W, 3) uint8 each) and ``solve`` (:meth:`solve_key`). Raises ValueError
        for bad options.
        """
        times = preview_times(count=count, spacing=spacing, ease=ease, interp=interp, unmatched=unmatched)
        if self.fa.image.shape != self.fb.image.shape:
            raise ValueError("frames: the inbetween preview needs keys of the same size")
        with self._lock:  # a snapshot; the work runs outside the lock so edits never wait for it
            version, result, solve, cached = self.version, self._result, self.solve_key(), self._plan
        if cached is not None and cached[0] is result and cached[1] == interp:
            plan = cached[2]
        else:
            plan = ib.plan_inbetween(self.fa, self.fb, result, interp=interp)
            with self._lock:
                self._plan = (result, interp, plan)
        drawn = ib.inbetween_frames(plan, times, unmatched=unmatched)
        return {
            "version": version,
            "solve": solve,
            "times": [0.0, *[round(float(t), 6) for t in times], 1.0],
            "images": [self.fa.image, *[im for _, im in drawn], self.fb.image],
        }

    def save_now(self) -> None:
        """Call the ``save`` callback (e.g. once after opening)."""
        with self._lock:
            if self._save is not None:
                self._save(self)

    def flush(self) -> None:
        """Wait for the ``save`` callback's background writes, if it has any (``flush()``)."""
        flush = getattr(self._save, "flush", None)
        if flush is not None:
            flush()

    # -- editing --------------------------------------------------------------------

    def _check_id(self, name: str, k: object, side: str) -> int:
        n = self.n_a if side == "a" else self.n_b
        if isinstance(k, bool) or not isinstance(k, int) or not 1 <= k <= n:
            raise ValueError(f"{name}: expected an area id of {side.upper()} in 1..{n}, got {k!r}")
        return k

    @staticmethod
    def _check_side(side: object) -> str:
        if side not in ("a", "b"):
            raise ValueError(f"side: expected 'a' or 'b', got {side!r}")
        return str(side)

    def _mutate(self, expected: int | None, change: Callable[[], bool]) -> dict[str, Any]:
        """Run ``change`` (which edits the fields and returns False for a no-op) under the lock,
        re-solve, bump the version and save; roll everything back if saving fails."""
        with self._lock:
            if expected is not None and expected != self.version:
                raise Conflict(f"version: the project changed (now version {self.version}, request made at {expected}); reload")
            saved = (self.history, self.position, self.version, self.method, dict(self.view), self._result)
            self.history = list(self.history)
            if not change():
                self.history = saved[0]
                return self.state()
            try:
                self._result = self._solve(self.constraints)
                self.version += 1
                if self._save is not None:
                    self._save(self)
            except BaseException:
                self.history, self.position, self.version, self.method, self.view, self._result = saved
                raise
            return self.state()

    def _edit(self, action: dict[str, Any], new: Constraints, expected: int | None) -> dict[str, Any]:
        new = _canon(new)

        def change() -> bool:
            if new == _canon(self.constraints):
                return False
            del self.history[self.position :]
            self.history.append(Edit(action, new))
            self.position += 1
            return True

        return self._mutate(expected, change)

    def _implied(self, dropped: list[tuple[int, int]]) -> set[tuple[int, int]]:
        """The forbidden pairs that the edits which forced ``dropped`` added as a side effect.

        When a forced pair is replaced or removed, they go with it: a mistaken click
        must not leave the right pairs of the neighbouring areas forbidden.
        """
        out: set[tuple[int, int]] = set()
        for p in dropped:
            for e in reversed(self.history[: self.position]):
                if e.action.get("op") == "pair" and (e.action.get("a"), e.action.get("b")) == p:
                    forbade = e.action.get("forbade", [])
                    out.update(tuple(q) for q in forbade if isinstance(q, list) and len(q) == 2)
                    break
        return out

    def pair(self, a: int, b: int, *, expected: int | None = None) -> dict[str, Any]:
        """Force (a, b), forbid the pairs ``a`` and ``b`` are in now, clear their marks.

        Forced pairs that name ``a`` or ``b`` are replaced, and the pairs their own edits
        forbade are allowed again.
        """
        a, b = self._check_id("a", a, "a"), self._check_id("b", b, "b")
        with self._lock:
            c = self.constraints
            dropped = [p for p in c.forced if (p[0] == a or p[1] == b) and p != (a, b)]
            implied = self._implied(dropped)
            old = [(x, y) for x, y in self._result.matching.pairs.tolist() if (x == a) != (y == b)]
            forbidden = [p for p in c.forbidden if p != (a, b) and p not in implied]
            forbade = [p for p in old if p not in forbidden]
            new = Constraints(
                forced=tuple(p for p in c.forced if p[0] != a and p[1] != b) + ((a, b),),
                forbidden=tuple(forbidden + forbade),
                unmatched_a=tuple(k for k in c.unmatched_a if k != a),
                unmatched_b=tuple(k for k in c.unmatched_b if k != b),
            )
            action = {"op": "pair", "a": a, "b": b, "forbade": [list(p) for p in forbade]}
            return self._edit(action, new, expected)

    def unpair(self, a: int, b: int, *, expected: int | None = None) -> dict[str, Any]:
        """Forbid the current pair (a, b); the matcher finds other partners if it can."""
        a, b = self._check_id("a", a, "a"), self._check_id("b", b, "b")
        with self._lock:
            if [a, b] not in self._result.matching.pairs.tolist():
                raise ValueError(f"a, b: A {a} and B {b} are not a matched pair")
            c = self.constraints
            new = Constraints(
                forced=tuple(p for p in c.forced if p != (a, b)),
                forbidden=c.forbidden + ((a, b),),
                unmatched_a=c.unmatched_a,
                unmatched_b=c.unmatched_b,
            )
            return self._edit({"op": "unpair", "a": a, "b": b}, new, expected)

    def no_match(self, side: str, k: int, *, expected: int | None = None) -> dict[str, Any]:
        """Mark area ``k`` of ``side`` as having no partner."""
        side = self._check_side(side)
        k = self._check_id("id", k, side)
        with self._lock:
            c = self.constraints
            col = 0 if side == "a" else 1
            implied = self._implied([p for p in c.forced if p[col] == k])
            new = Constraints(
                forced=tuple(p for p in c.forced if p[col] != k),
                forbidden=tuple(p for p in c.forbidden if p not in implied),
                unmatched_a=c.unmatched_a + ((k,) if side == "a" and k not in c.unmatched_a else ()),
                unmatched_b=c.unmatched_b + ((k,) if side == "b" and k not in c.unmatched_b else ()),
            )
            return self._edit({"op": "no_match", "side": side, "id": k}, new, expected)

    def clear(self, side: str, k: int, *, expected: int | None = None) -> dict[str, Any]:
        """Drop every correction that names area ``k`` of ``side`` (back to automatic)."""
        side = self._check_side(side)
        k = self._check_id("id", k, side)
        with self._lock:
            c = self.constraints
            col = 0 if side == "a" else 1
            implied = self._implied([p for p in c.forced if p[col] == k])
            new = Constraints(
                forced=tuple(p for p in c.forced if p[col] != k),
                forbidden=tuple(p for p in c.forbidden if p[col] != k and p not in implied),
                unmatched_a=tuple(x for x in c.unmatched_a if side != "a" or x != k),
                unmatched_b=tuple(x for x in c.unmatched_b if side != "b" or x != k),
            )
            return self._edit({"op": "clear", "side": side, "id": k}, new, expected)

    def reset(self, *, expected: int | None = None) -> dict[str, Any]:
        """Drop all corrections (an edit like any other: it can be undone)."""
        return self._edit({"op": "reset"}, Constraints(), expected)

    def undo(self, *, expected: int | None = None) -> dict[str, Any]:
        """Go back one edit; :class:`Conflict` when there is none."""
        def change() -> bool:
            if self.position == 0:
                raise Conflict("undo: nothing to undo")
            self.position -= 1
            return True

        return self._mutate(expected, change)

    def redo(self, *, expected: int | None = None) -> dict[str, Any]:
        """Re-apply the next undone edit; :class:`Conflict` when there is none."""
        def change() -> bool:
            if self.position == len(self.history):
                raise Conflict("redo: nothing to redo")
            self.position += 1
            return True

        return self._mutate(expected, change)

    def set_method(self, method: str, *, expected: int | None = None) -> dict[str, Any]:
        """Re-solve with another matcher (not an undoable edit)."""
        if method not in METHODS:
            raise ValueError(f"method: expected one of {', '.join(METHODS)}, got {method!r}")

        def change() -> bool:
            if method == self.method:
                return False
            self.method = method
            return True

        return self._mutate(expected, change)

    def set_view(self, view: dict[str, Any], *, expected: int | None = None) -> dict[str, Any]:
        """Update the saved view settings (``mode``, ``count``, ``spacing``, ``onion``)."""
        new = {**self.view, **check_view(view, strict=True)}

        def change() -> bool:
            if new == self.view:
                return False
            self.view = new
            return True

        return self._mutate(expected, change)
