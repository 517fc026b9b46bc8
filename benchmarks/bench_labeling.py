"""Labeling quality per data set and preset: purity, areas vs gt segments, time per frame.

    python benchmarks/bench_labeling.py             # writes the "labeling" section
    python benchmarks/bench_labeling.py --no-report

Data sets: every frame of ``real/dog`` (1600x1000) and ``real/cels`` (about 400x800),
read in place from ``../shared/data``, and 10 synthetic 720x960 frames (A of ``ca``
seeds 0-9), clean and with the degradations ``shade,gaps,scan,jpeg``, whose part-id
maps are the truth. Purity is ``nakawari.evaluate.labeling_purity`` of
``Labeling.filled``; gt segments are ``nakawari.evaluate.gt_segments`` (>= 10 px).
The time is the wall time of one ``nakawari.label.label_areas`` call (median over the
frames).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _report import DATA, update_section  # noqa: E402

PRESET_ORDER = ("paper", "default")


def datasets():
    """(name, [(image, gt), ...]) for each available data set."""
    from nakawari import io as nio
    from nakawari import synth

    for name in ("dog", "cels"):
        root = DATA / "real" / name
        if not root.is_dir():
            print(f"skipping {root}: not available", file=sys.stderr)
            continue
        files = sorted((root / "line").glob("*.png"))
        yield f"real/{name}", [(nio.read_image(f), nio.read_image(root / "gt" / f.name)) for f in files]
    for label, degr in (("synthetic ca", ()), ("synthetic ca + shade,gaps,scan,jpeg", ("shade", "gaps", "scan", "jpeg"))):
        cases = synth.generate_suite("ca", count=10, seed=0, degradations=degr)
        yield label, [(c.a, c.parts_a) for c in cases]


def main() -> None:
    from nakawari.evaluate import gt_segments, labeling_purity
    from nakawari.label import PRESETS, label_areas

    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--no-report", action="store_true", help="print only, do not touch docs/benchmarks.md")
    args = p.parse_args()
    t0 = time.perf_counter()
    rows = []
    for name, items in datasets():
        shape = items[0][0].shape
        segs = [int(gt_segments(gt).max()) for _, gt in items]
        for preset in PRESET_ORDER:
            purity, areas, big, secs = [], [], [], []
            for image, gt in items:
                t = time.perf_counter()
                lab = label_areas(image, params=PRESETS[preset])
                secs.append(time.perf_counter() - t)
                purity.append(labeling_purity(lab.filled, gt))
                areas.append(lab.n)
                big.append(int((lab.areas >= 10).sum()))
            rows.append(
                f"| {name} | {shape[1]}x{shape[0]} | {preset} | {len(items)} | {np.mean(purity):.4f} | "
                f"{np.min(purity):.4f} | {np.mean(areas):.1f} | {np.mean(big):.1f} | {np.mean(segs):.1f} | "
                f"{np.median(secs):.3f} |"
            )
            print(rows[-1], file=sys.stderr)
    body = "\n".join(
        [
            "Purity: share of ground-truth non-line pixels whose predicted area's majority gt colour "
            "is their own (formula in `docs/evaluation.md`); mean and worst frame. Areas: closed areas "
            "found (all, and those of >= 10 px); gt segments: connected areas of one gt colour of "
            ">= 10 px. Time: median wall time of one `label_areas` call per frame (the first size of "
            "a data set is given; real/cels frames differ in size).",
            "",
            "| data set | frame | preset | frames | purity (mean) | purity (min) | areas | areas >= 10 px | gt segments | s per frame |",
            "|---|---|---|---:|---:|---:|---:|---:|---:|---:|",
            *rows,
            "",
            f"Run time: {time.perf_counter() - t0:.0f} s.",
        ]
    )
    print(body)
    if not args.no_report:
        update_section("labeling", "Labeling", body)


if __name__ == "__main__":
    main()
