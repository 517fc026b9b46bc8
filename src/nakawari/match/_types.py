"""Result and constraint types shared by the matchers."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Constraints", "Matching", "one_to_one"]


@dataclass(frozen=True)
class Constraints:
    """User corrections, honoured by every matcher.

    Attributes
    ----------
    forced : tuple of (a, b)
        Pairs that must be matched.
    forbidden : tuple of (a, b)
        Pairs that must not be matched.
    unmatched_a, unmatched_b : tuple of int
        Areas the user marked "no match".
    """

    forced: tuple[tuple[int, int], ...] = ()
    forbidden: tuple[tuple[int, int], ...] = ()
    unmatched_a: tuple[int, ...] = ()
    unmatched_b: tuple[int, ...] = ()

    @classmethod
    def from_corrections(
        cls, corrections: dict, n_a: int, n_b: int
    ) -> tuple["Constraints", list[str]]:
        """Constraints from a saved ``corrections`` object (see docs/format.md).

        Corrections that refer to areas that no longer exist (a keyframe changed) are
        dropped, and so is the earlier of two forced pairs that share an area (the later
        correction wins). Returns the constraints and a list of warnings.

        >>> c, w = Constraints.from_corrections(
        ...     {"forced": [[1, 2], [1, 3], [9, 9]], "forbidden": [], "unmatched_a": [2],
        ...      "unmatched_b": []}, 3, 3)
        >>> c.forced, c.unmatched_a, len(w)
        (((1, 3),), (2,), 1)
        """

        def ok_pair(p: list) -> bool:
            return 1 <= int(p[0]) <= n_a and 1 <= int(p[1]) <= n_b

        forced_in = [(int(p[0]), int(p[1])) for p in corrections.get("forced", []) if ok_pair(p)]
        forced: list[tuple[int, int]] = []
        seen_a: set[int] = set()
        seen_b: set[int] = set()
        for a, b in reversed(forced_in):
            if a not in seen_a and b not in seen_b:
                forced.append((a, b))
                seen_a.add(a)
                seen_b.add(b)
        forced.reverse()
        forbidden = [(int(p[0]), int(p[1])) for p in corrections.get("forbidden", []) if ok_pair(p)]
        un_a = [int(k) for k in corrections.get("unmatched_a", []) if 1 <= int(k) <= n_a]
        un_b = [int(k) for k in corrections.get("unmatched_b", []) if 1 <= int(k) <= n_b]
        total = sum(len(corrections.get(k, [])) for k in ("forced", "forbidden", "unmatched_a", "unmatched_b"))
        dropped = total - len(forced) - len(forbidden) - len(un_a) - len(un_b)
        warnings = [f"{dropped} saved correction(s) no longer apply and were dropped"] if dropped else []
        return cls(tuple(forced), tuple(forbidden), tuple(un_a), tuple(un_b)), warnings

    def validate(self, n_a: int, n_b: int) -> None:
        """Raise ValueError naming the first constraint that refers to a missing area."""
        for name, pairs in (("forced", self.forced), ("forbidden", self.forbidden)):
            for a, b in pairs:
                if not (1 <= a <= n_a and 1 <= b <= n_b):
                    raise ValueError(
                        f"constraints.{name}: pair ({a}, {b}) is out of range, "
                        f"expected 1..{n_a} for A and 1..{n_b} for B"
                    )
        for name, ids, n in (("unmatched_a", self.unmatched_a, n_a), ("unmatched_b", self.unmatched_b, n_b)):
            for k in ids:
                if not 1 <= k <= n:
                    raise ValueError(f"constraints.{name}: area {k} is out of range 1..{n}")
        seen_a = [a for a, _ in self.forced]
        seen_b = [b for _, b in self.forced]
        if len(set(seen_a)) != len(seen_a) or len(set(seen_b)) != len(seen_b):
            raise ValueError("constraints.forced: an area appears in two forced pairs")


@dataclass(frozen=True)
class Matching:
    """An area correspondence between frames A and B.

    Attributes
    ----------
    pairs : (M, 2) int64
        Matched (a, b) area ids, each pair once. An area appears in more than one pair
        only where a matcher reports a many-to-one match (an area split by an occluder).
    scores : (M,) float64
        Score of each pair (matcher-specific scale; higher is better).
    user : (M,) bool
        True where the pair comes from a user constraint.
    n_a, n_b : int
        Number of areas in A and B.
    method : str
        Name of the matcher.
    """

    pairs: np.ndarray
    scores: np.ndarray
    user: np.ndarray
    n_a: int
    n_b: int
    method: str

    def a_to_b(self) -> np.ndarray:
        """(n_a + 1,) partner in B of each area of A (best-scoring one), 0 for no match."""
        return self._best(0, self.n_a)

    def b_to_a(self) -> np.ndarray:
        """(n_b + 1,) partner in A of each area of B (best-scoring one), 0 for no match."""
        return self._best(1, self.n_b)

    def _best(self, side: int, n: int) -> np.ndarray:
        out = np.zeros(n + 1, dtype=np.int64)
        best = np.full(n + 1, -np.inf)
        for (a, b), s in zip(self.pairs.tolist(), self.scores.tolist()):
            k, other = (a, b) if side == 0 else (b, a)
            if s > best[k]:
                best[k], out[k] = s, other
        return out


def one_to_one(
    proposals: list[tuple[float, int, int]],
    n_a: int,
    n_b: int,
    constraints: Constraints,
    method: str,
) -> Matching:
    """Accept proposals (score, a, b) best first, each area once; forced pairs first."""
    used_a = set(constraints.unmatched_a)
    used_b = set(constraints.unmatched_b)
    forbidden = set(constraints.forbidden)
    pairs: list[tuple[int, int]] = []
    scores: list[float] = []
    user: list[bool] = []
    for a, b in constraints.forced:
        pairs.append((a, b))
        scores.append(1.0)
        user.append(True)
        used_a.add(a)
        used_b.add(b)
    for s, a, b in sorted(proposals, key=lambda p: (-p[0], p[1], p[2])):
        if s <= 0 or a in used_a or b in used_b or (a, b) in forbidden:
            continue
        pairs.append((a, b))
        scores.append(float(s))
        user.append(False)
        used_a.add(a)
        used_b.add(b)
    order = np.lexsort((np.array([p[1] for p in pairs]), np.array([p[0] for p in pairs]))) if pairs else np.zeros(0, int)
    return Matching(
        pairs=np.array(pairs, dtype=np.int64).reshape(-1, 2)[order],
        scores=np.array(scores, dtype=np.float64)[order],
        user=np.array(user, dtype=bool)[order],
        n_a=n_a,
        n_b=n_b,
        method=method,
    )
