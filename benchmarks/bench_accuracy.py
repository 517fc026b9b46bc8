"""Accuracy of every matching method on real/dog, real/cels and synthetic Ca-Cd.

    python benchmarks/bench_accuracy.py             # writes the "accuracy" section
    python benchmarks/bench_accuracy.py --count 5 --no-report

The same runs as ``nakawari eval --data ../shared/data/real/dog --data
../shared/data/real/cels --synthetic ca,cb,cc,cd --count 20 --seed 0`` (every method of
``nakawari.match.METHODS`` plus the ``overlap`` baseline, default preset), through the
same functions (``nakawari.evaluate``), printed as the same tables.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _report import DATA, update_section  # noqa: E402


def main() -> None:
    from nakawari import evaluate as ev
    from nakawari import io as nio
    from nakawari import synth

    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--methods", default=",".join(ev.method_names()), help="comma list (default: %(default)s)")
    p.add_argument("--count", type=int, default=20, help="synthetic cases per kind (default: %(default)s)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--no-report", action="store_true", help="print only, do not touch docs/benchmarks.md")
    args = p.parse_args()
    methods = ev.check_methods(args.methods.split(","))
    t0 = time.perf_counter()
    frames: list = []
    pairs: list = []
    timing = []
    for name in ("dog", "cels"):
        root = DATA / "real" / name
        if not root.is_dir():
            print(f"skipping {root}: not available", file=sys.stderr)
            continue
        files = sorted((root / "line").glob("*.png"))
        items = ((str(f), nio.read_image(f), nio.read_image(root / "gt" / f.name)) for f in files)
        t = time.perf_counter()
        f, pr = ev.evaluate_sequence(items, methods, dataset=name, step=lambda s: print(s, file=sys.stderr))
        timing.append(f"{name} {time.perf_counter() - t:.0f} s")
        frames += f
        pairs += pr
    for kind in synth.KINDS:
        t = time.perf_counter()
        f, pr = ev.evaluate_cases(
            synth.generate_suite(kind, count=args.count, seed=args.seed),
            methods,
            step=lambda s: print(s, file=sys.stderr),
        )
        timing.append(f"{kind} {time.perf_counter() - t:.0f} s")
        frames += f
        pairs += pr
    body = (
        f"Methods {', '.join(f'`{m}`' for m in methods)} (`overlap`: each area to the area it overlaps "
        "most at the same coordinates, no motion model). Real data: every consecutive pair of "
        "`real/dog` (9 pairs) and `real/cels` (5 pairs), scored by colour transfer. Synthetic: "
        f"{args.count} cases per cut, seeds {args.seed}..{args.seed + args.count - 1}, 720x960, no "
        "degradation; the part-id maps are the exact truth. Formulas: `docs/evaluation.md`. "
        "Default labeling preset.\n\n"
        + ev.format_tables(frames, pairs)
        + f"\nRun time: {time.perf_counter() - t0:.0f} s ({', '.join(timing)}).\n"
    )
    print(body)
    if not args.no_report:
        update_section("accuracy", "Accuracy", body)


if __name__ == "__main__":
    main()
