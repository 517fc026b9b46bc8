"""Speed and peak memory of the match pipeline, per stage, and how time grows with areas.

    python benchmarks/bench_speed.py            # writes the "speed" section of docs/benchmarks.md
    python benchmarks/bench_speed.py --no-report

Test frames are synthetic Voronoi sheets (``nakawari.synth.generate_many_areas``): ~250
areas at 960x540, 1920x1080 and 3840x2160 (line width 3 px at 1080 lines, scaled with
the height, at least 2 px), and 50 to 1,000 areas at 1920x1080. The frames are made by a
subprocess and written to a temporary folder; every measurement runs in a fresh
subprocess of this small parent, so its peak resident memory
(``resource.getrusage(RUSAGE_SELF).ru_maxrss``, which on Linux starts at the parent's
resident size) belongs to that run alone. The same subprocess times the reference operations a reader needs to judge the
figures: reading both images, one plain AKAZE detect+compute, one
``cv2.connectedComponents``.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

SIZES = ((540, 960), (1080, 1920), (2160, 3840))
SCALING = (50, 100, 200, 400, 700, 1000)
STAGES = ("label", "depth", "features", "match", "strokes")


def _rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # KiB on Linux


def child(folder: str) -> None:
    """Run the pipeline on folder/a.png, folder/b.png and print one JSON line."""
    import cv2

    from nakawari import io as nio
    from nakawari.depth import estimate_depth
    from nakawari.label import label_areas
    from nakawari.match import DEFAULT_METHOD, METHODS, frame_features, match, pair_features
    from nakawari.strokes import match_strokes, trace_strokes

    base = _rss_mb()
    out: dict = {"rss_imports_mb": base, "method": DEFAULT_METHOD}
    t = time.perf_counter()
    a, b = nio.read_image(Path(folder) / "a.png"), nio.read_image(Path(folder) / "b.png")
    out["ref_read_both"] = time.perf_counter() - t
    times = dict.fromkeys(STAGES, 0.0)
    t = time.perf_counter()
    la, lb = label_areas(a), label_areas(b)
    times["label"] = time.perf_counter() - t
    t = time.perf_counter()
    da, db = estimate_depth(la), estimate_depth(lb)
    times["depth"] = time.perf_counter() - t
    t = time.perf_counter()
    fa = frame_features(cv2.cvtColor(a, cv2.COLOR_RGB2GRAY), la)
    fb = frame_features(cv2.cvtColor(b, cv2.COLOR_RGB2GRAY), lb)
    pf = pair_features(fa, la, fb, lb)
    times["features"] = time.perf_counter() - t
    per_method = {}
    for method in METHODS:
        best = np.inf
        for _ in range(3 if method != DEFAULT_METHOD else 1):
            t = time.perf_counter()
            m = match(la, lb, pf, method=method, depth_a=da, depth_b=db)
            best = min(best, time.perf_counter() - t)
        per_method[method] = best
    m = match(la, lb, pf, method=DEFAULT_METHOD, depth_a=da, depth_b=db)
    times["match"] = per_method[DEFAULT_METHOD]
    # re-solving after one user correction, as the UI does: features reused, one pair of
    # the automatic result swapped for a wrong one that the user forces
    from nakawari.match import Constraints

    (a1, b1), (_, b2) = m.pairs[1].tolist(), m.pairs[2].tolist()
    fix = Constraints(forced=((a1, b2),), forbidden=((a1, b1),))
    best = np.inf
    for _ in range(5):
        t = time.perf_counter()
        match(la, lb, pf, method=DEFAULT_METHOD, depth_a=da, depth_b=db, constraints=fix)
        best = min(best, time.perf_counter() - t)
    out["resolve"] = best
    t = time.perf_counter()
    sa, sb = trace_strokes(la), trace_strokes(lb)
    match_strokes(sa, sb, m, la, lb)
    times["strokes"] = time.perf_counter() - t
    out["rss_peak_mb"] = _rss_mb()
    from nakawari._cv import _akaze_factory  # OpenCV 4/5 bridge; same threshold as the pipeline

    gray = cv2.cvtColor(a, cv2.COLOR_RGB2GRAY)
    detector = _akaze_factory()(threshold=0.001)
    t = time.perf_counter()
    detector.detectAndCompute(gray, None)
    out["ref_akaze_one_frame"] = time.perf_counter() - t
    binary = (gray >= 220).astype(np.uint8)
    t = time.perf_counter()
    cv2.connectedComponents(binary, connectivity=4)
    out["ref_connected_components"] = time.perf_counter() - t
    out.update(times=times, match_per_method=per_method, areas=[la.n, lb.n], pairs=int(len(m.pairs)))
    print(json.dumps(out))


def run_child(folder: Path, repeat: int) -> dict:
    """Best (smallest) time of ``repeat`` fresh subprocesses per figure; largest peak RSS."""
    runs = []
    for _ in range(repeat):
        res = subprocess.run(
            [sys.executable, __file__, "--child", str(folder)], capture_output=True, text=True, check=False
        )
        if res.returncode != 0:
            raise SystemExit(f"child failed on {folder}:\n{res.stderr}")
        runs.append(json.loads(res.stdout.strip().splitlines()[-1]))
    out = dict(runs[0])
    for key in ("times", "match_per_method"):
        out[key] = {k: min(r[key][k] for r in runs) for k in runs[0][key]}
    for key in ("ref_read_both", "ref_akaze_one_frame", "ref_connected_components", "rss_imports_mb", "resolve"):
        out[key] = min(r[key] for r in runs)
    out["rss_peak_mb"] = max(r["rss_peak_mb"] for r in runs)
    return out


def make_frames(folder: str, n_areas: int, height: int, width: int) -> None:
    """Write folder/a.png and folder/b.png (run in its own subprocess, see :func:`frames`)."""
    from nakawari import io as nio
    from nakawari.synth import generate_many_areas

    size = (height, width)
    case = generate_many_areas(n_areas, seed=0, size=size, line_width=max(2.0, 3.0 * height / 1080))
    nio.write_png(Path(folder) / "a.png", case.a)
    nio.write_png(Path(folder) / "b.png", case.b)


def frames(folder: Path, n_areas: int, size: tuple[int, int]) -> Path:
    """Test frames made in a subprocess, so this process stays small: on Linux a child's
    ``ru_maxrss`` starts at its parent's resident size."""
    d = folder / f"{n_areas}_{size[0]}x{size[1]}"
    d.mkdir()
    cmd = [sys.executable, __file__, "--make", str(d), str(n_areas), str(size[0]), str(size[1])]
    res = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if res.returncode != 0:
        raise SystemExit(f"making frames failed:\n{res.stderr}")
    return d


def fit_exponent(n: list[float], t: list[float]) -> float:
    """Slope of log t against log n (least squares): time ~ n ** slope."""
    return float(np.polyfit(np.log(n), np.log(t), 1)[0])


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--child", help=argparse.SUPPRESS)
    p.add_argument("--make", nargs=4, help=argparse.SUPPRESS)
    p.add_argument("--repeat", type=int, default=3, help="subprocess runs per measurement (default: %(default)s)")
    p.add_argument("--no-report", action="store_true", help="print only, do not touch docs/benchmarks.md")
    args = p.parse_args()
    if args.child:
        child(args.child)
        return
    if args.make:
        make_frames(args.make[0], *(int(x) for x in args.make[1:]))
        return
    load = os.getloadavg()
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        tmpd = Path(tmp)
        by_size = []
        for size in SIZES:
            r = run_child(frames(tmpd, 250, size), args.repeat)
            by_size.append((size, r))
            print(f"{size[1]}x{size[0]}: {r['times']} peak {r['rss_peak_mb']:.0f} MB", file=sys.stderr)
        scaling = []
        for n in SCALING:
            r = run_child(frames(tmpd, n, (1080, 1920)), args.repeat)
            scaling.append((n, r))
            print(f"{n} areas: {r['areas']} {r['times']}", file=sys.stderr)
    end = os.getloadavg()
    method = by_size[0][1]["method"]
    methods = list(by_size[0][1]["match_per_method"])

    lines = [
        f"Pipeline stages for two frames (A and B) with the default preset and method `{method}`; "
        f"wall time in seconds, the best of {args.repeat} fresh subprocesses per figure (inside each, "
        "the match stage of the other methods is the best of 3 calls). Peak RSS is the largest "
        "`ru_maxrss` of those subprocesses; \"after imports\" is its value before reading the images. Frames: `generate_many_areas(250, seed=0)`, line width "
        "max(2, 3 * height / 1080) px.",
        "",
        "| frame | areas A/B | " + " | ".join(STAGES) + " | total | peak RSS (MB) | after imports (MB) |",
        "|---|---:|" + "---:|" * (len(STAGES) + 3),
    ]
    for size, r in by_size:
        tt = r["times"]
        lines.append(
            f"| {size[1]}x{size[0]} | {r['areas'][0]}/{r['areas'][1]} | "
            + " | ".join(f"{tt[s]:.3f}" for s in STAGES)
            + f" | {sum(tt.values()):.2f} | {r['rss_peak_mb']:.0f} | {r['rss_imports_mb']:.0f} |"
        )
    lines += [
        "",
        "Reference operations in the same subprocesses (seconds, best of the runs): reading both PNGs with "
        "`nakawari.io.read_image`, one AKAZE `detectAndCompute` on frame A (threshold 0.001, as in the pipeline), one "
        "`cv2.connectedComponents` (4-connected) of frame A's binarized image.",
        "",
        "| frame | read both images | AKAZE, one frame | connectedComponents |",
        "|---|---:|---:|---:|",
    ]
    for size, r in by_size:
        lines.append(
            f"| {size[1]}x{size[0]} | {r['ref_read_both']:.3f} | {r['ref_akaze_one_frame']:.3f} | "
            f"{r['ref_connected_components']:.4f} |"
        )
    lines += [
        "",
        f"Re-solving after one user correction (method `{method}`, features reused, one pair of the "
        "automatic result replaced by a forced wrong one; best of 5 calls, seconds), as the correction UI does:",
        "",
        "| frame | areas A/B | re-solve |",
        "|---|---:|---:|",
    ]
    for size, r in by_size:
        lines.append(f"| {size[1]}x{size[0]} | {r['areas'][0]}/{r['areas'][1]} | {r['resolve']:.3f} |")
    lines += [
        "",
        "Growth with the number of areas at 1920x1080 (`generate_many_areas(n, seed=0)`); seconds. "
        "The exponent k is the least-squares slope of log(time) against log(areas of A): time ~ areas^k.",
        "",
        "| areas A | " + " | ".join(STAGES) + " | total | " + " | ".join(f"match `{m}`" for m in methods) + " |",
        "|---:|" + "---:|" * (len(STAGES) + 1 + len(methods)),
    ]
    n_areas = [r["areas"][0] for _, r in scaling]
    for (n, r), na in zip(scaling, n_areas):
        tt = r["times"]
        lines.append(
            f"| {na} | " + " | ".join(f"{tt[s]:.3f}" for s in STAGES) + f" | {sum(tt.values()):.2f} | "
            + " | ".join(f"{r['match_per_method'][m]:.4f}" for m in methods) + " |"
        )
    expo = [fit_exponent(n_areas, [max(r["times"][s], 1e-6) for _, r in scaling]) for s in STAGES]
    expo_total = fit_exponent(n_areas, [sum(r["times"].values()) for _, r in scaling])
    expo_m = [fit_exponent(n_areas, [max(r["match_per_method"][m], 1e-6) for _, r in scaling]) for m in methods]
    lines.append(
        "| exponent k | " + " | ".join(f"{e:.2f}" for e in expo) + f" | {expo_total:.2f} | "
        + " | ".join(f"{e:.2f}" for e in expo_m) + " |"
    )
    lines += [
        "",
        f"Load average (1, 5, 15 min) at the start: {load[0]:.2f}, {load[1]:.2f}, {load[2]:.2f}, at the end: "
        f"{end[0]:.2f}, {end[1]:.2f}, {end[2]:.2f} (the machine is shared with other jobs; times are wall clock). Run time of this script: {time.perf_counter() - t0:.0f} s.",
    ]
    body = "\n".join(lines)
    print(body)
    if not args.no_report:
        from _report import update_section

        update_section("speed", "Speed and memory", body)


if __name__ == "__main__":
    main()
