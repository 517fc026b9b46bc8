"""Summaries of evaluation scores: the paper's tables as Markdown, and a JSON document."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict

import numpy as np

from ._runner import FrameScore, PairScore

__all__ = ["format_tables", "results_document", "summarise"]

#: JSON document version.
VERSION = 1


def _order(items: Sequence[str]) -> list[str]:
    out: list[str] = []
    for x in items:
        if x not in out:
            out.append(x)
    return out


def summarise(pairs: Sequence[PairScore]) -> dict[str, dict[str, dict[str, float | int | None]]]:
    """Means over the pairs of each (method, data set).

    Returns ``{method: {dataset: {"pairs", "colour", "area", "line", "corrections",
    "incomplete"}}}``: ``colour``, ``area`` and ``line`` are mean accuracies in [0, 1]
    (``colour`` is :attr:`ColourTransfer.mean`), ``corrections`` the mean count and
    ``incomplete`` the number of pairs where the simulated user hit the cap. Metrics a
    data set does not have are None.
    """
    out: dict[str, dict[str, dict[str, float | int | None]]] = {}
    for method in _order([p.method for p in pairs]):
        out[method] = {}
        for ds in _order([p.dataset for p in pairs]):
            sel = [p for p in pairs if p.method == method and p.dataset == ds]
            if not sel:
                continue

            def mean(values: list) -> float | None:
                vals = [v for v in values if v is not None]
                return float(np.mean(vals)) if vals else None

            out[method][ds] = {
                "pairs": len(sel),
                "colour": mean([p.colour.mean for p in sel]),
                "area": mean([p.area.accuracy if p.area else None for p in sel]),
                "line": mean([p.line.accuracy if p.line else None for p in sel]),
                "corrections": mean([p.corrections for p in sel]),
                "incomplete": sum(1 for p in sel if p.complete is False) if any(p.complete is not None for p in sel) else None,
            }
    return out


def _markdown(header: list[str], rows: list[list[str]]) -> str:
    width = [max(len(r[k]) for r in [header, *rows]) for k in range(len(header))]

    def line(cells: list[str]) -> str:
        return "| " + " | ".join(c.ljust(w) if k == 0 else c.rjust(w) for k, (c, w) in enumerate(zip(cells, width))) + " |"

    sep = "|" + "|".join("-" * (w + 1) + ":" if k else "-" * (w + 2) for k, w in enumerate(width)) + "|"
    return "\n".join([line(header), sep, *(line(r) for r in rows)])


def format_tables(frames: Sequence[FrameScore], pairs: Sequence[PairScore]) -> str:
    """The scores as Markdown tables: rows are methods, columns data sets or cuts.

    Tables: colour-transfer accuracy [%] (all data sets); for synthetic cases AreaMatch
    [%] (the paper's Table 1), mean corrections to complete (Table 2) and LineMatch [%];
    then the labeling of each data set (areas, gt segments, purity). Cells are means over
    the pairs of a column; ``-`` where a column lacks the metric; a ``*`` after a
    correction count marks columns where the user hit the cap on some pair.
    """
    summary = summarise(pairs)
    methods = list(summary)
    datasets = _order([p.dataset for p in pairs])
    blocks = []
    specs = [
        ("colour", "Colour-transfer accuracy [%] (mean of A->B and B->A over ground-truth segments)", 100.0, "{:.1f}"),
        ("area", "AreaMatch [%]", 100.0, "{:.1f}"),
        ("corrections", "Corrections to complete (mean per pair)", 1.0, "{:.1f}"),
        ("line", "LineMatch [%]", 100.0, "{:.1f}"),
    ]
    for key, title, scale, fmt in specs:
        cols = [d for d in datasets if any(summary[m].get(d, {}).get(key) is not None for m in methods)]
        if not cols:
            continue
        rows = []
        for m in methods:
            cells = [m]
            for d in cols:
                s = summary[m].get(d)
                v = None if s is None else s[key]
                cell = "-" if v is None else fmt.format(v * scale)
                if key == "corrections" and s is not None and s["incomplete"]:
                    cell += "*"
                cells.append(cell)
            rows.append(cells)
        counts = ", ".join(f"{d}: {summary[methods[0]].get(d, {}).get('pairs', 0)}" for d in cols)
        blocks.append(f"{title}; pairs per column: {counts}\n\n" + _markdown(["method", *cols], rows))
    if frames:
        rows = []
        for d in _order([f.dataset for f in frames]):
            sel = [f for f in frames if f.dataset == d]
            rows.append(
                [
                    d,
                    str(len(sel)),
                    f"{np.mean([f.areas for f in sel]):.1f}",
                    f"{np.mean([f.segments for f in sel]):.1f}",
                    f"{np.mean([f.purity for f in sel]):.4f}",
                ]
            )
        blocks.append(
            "Labeling (means per frame)\n\n"
            + _markdown(["data set", "frames", "areas", "gt segments", "purity"], rows)
        )
    return "\n\n".join(blocks) + "\n"


def results_document(
    frames: Sequence[FrameScore], pairs: Sequence[PairScore], *, meta: dict | None = None
) -> dict:
    """A JSON-serialisable document of all scores (no timings, so it is reproducible).

    Keys: ``version``, ``meta`` (as given: command options), ``summary``
    (:func:`summarise`), ``frames`` and ``pairs`` (one object per score, the dataclass
    fields; nested scores as objects, missing ones as null).
    """
    return {
        "version": VERSION,
        "meta": dict(meta or {}),
        "summary": summarise(pairs),
        "frames": [asdict(f) for f in frames],
        "pairs": [asdict(p) for p in pairs],
    }
