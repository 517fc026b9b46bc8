"""Which pairs a batch runs: natural order of the keyframes, pairs files, folder names."""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import PurePath

__all__ = ["PAIR_SEPARATOR", "Pair", "consecutive_pairs", "natural_key", "pairs_from_rows", "sort_naturally"]

#: Separates the two keyframe names in a pair's folder name, ``OUT/<a>__<b>/``.
PAIR_SEPARATOR = "__"
_DIGITS = re.compile(r"(\d+)")


def natural_key(name: str) -> tuple:
    """Sort key that orders digit runs by value: ``k2`` before ``k10``.

    Text is compared case-insensitively; ties (``k01`` and ``k1``) fall back to the name.

    Examples
    --------
    >>> sorted(["k10.png", "k2.png", "K1.png", "k01b.png"], key=natural_key)
    ['K1.png', 'k01b.png', 'k2.png', 'k10.png']
    """
    parts = _DIGITS.split(name)
    return (tuple(int(p) if k % 2 else p.casefold() for k, p in enumerate(parts)), name)


def sort_naturally(names: Sequence[str]) -> tuple[str, ...]:
    """``names`` in natural order (see :func:`natural_key`)."""
    return tuple(sorted(names, key=natural_key))


@dataclass(frozen=True)
class Pair:
    """Two keyframes, by file name inside KEYS_DIR, and the name of their folder.

    Examples
    --------
    >>> Pair("k01.png", "k02.png").name
    'k01__k02'
    """

    a: str
    b: str

    @property
    def name(self) -> str:
        """``<stem of a>__<stem of b>``: the pair's folder inside OUT."""
        return f"{PurePath(self.a).stem}{PAIR_SEPARATOR}{PurePath(self.b).stem}"


def _check_stems(names: Sequence[str], where: str) -> None:
    by_stem: dict[str, list[str]] = {}
    for n in names:
        by_stem.setdefault(PurePath(n).stem, []).append(n)
    for stem, group in sorted(by_stem.items()):
        if len(set(group)) > 1:
            raise ValueError(
                f"{where}: expected keyframe names that differ before the suffix (they name the pair folders), "
                f"got {', '.join(sorted(set(group)))}"
            )


def consecutive_pairs(names: Sequence[str]) -> tuple[Pair, ...]:
    """Each keyframe with the next one, in natural order.

    Raises
    ------
    ValueError
        Fewer than two keyframes, or two keyframes with the same stem (``k1.png``, ``k1.jpg``).

    Examples
    --------
    >>> [p.name for p in consecutive_pairs(["k10.png", "k9.png", "k8.png"])]
    ['k8__k9', 'k9__k10']
    """
    ordered = sort_naturally(names)
    if len(ordered) < 2:
        raise ValueError(f"keyframes: expected at least 2 image files, got {len(ordered)}")
    _check_stems(ordered, "keyframes")
    return tuple(Pair(a, b) for a, b in zip(ordered[:-1], ordered[1:]))


def pairs_from_rows(rows: Sequence[tuple[str, Sequence[str]]], available: Sequence[str]) -> tuple[Pair, ...]:
    """Check the rows of a pairs file against the keyframes of KEYS_DIR.

    Parameters
    ----------
    rows : sequence of (where, cells)
        From :func:`nakawari.io._batch.read_pairs_file`; ``where`` names the row in messages.
    available : sequence of str
        The keyframe file names in KEYS_DIR.

    Raises
    ------
    ValueError
        ``"<where>: <problem>"`` for a row that is not two distinct known names, a pair
        listed twice, or no rows at all.

    Examples
    --------
    >>> [p.name for p in pairs_from_rows([("line 1", ["b.png", "a.png"])], ["a.png", "b.png"])]
    ['b__a']
    """
    known = set(available)
    pairs: list[Pair] = []
    seen: dict[str, str] = {}
    for where, cells in rows:
        if len(cells) != 2 or not all(cells):
            raise ValueError(f"{where}: expected two keyframe names a,b, got {','.join(cells)!r}")
        a, b = cells
        for name in (a, b):
            if name not in known:
                raise ValueError(f"{where}: expected the name of an image file in KEYS_DIR, got {name!r}")
        if a == b:
            raise ValueError(f"{where}: expected two different keyframes, got {a!r} twice")
        pair = Pair(a, b)
        if pair.name in seen:
            raise ValueError(f"{where}: expected each pair once, got {pair.name} again (first at {seen[pair.name]})")
        seen[pair.name] = where
        pairs.append(pair)
    if not pairs:
        raise ValueError("pairs: expected at least one pair, got none")
    _check_stems(sorted({n for p in pairs for n in (p.a, p.b)}), "pairs")
    return tuple(pairs)
