"""Inbetween quality (chamfer distance to the true middle frame) and speed.

For every key pair the generated middle frame (t = 0.5) is compared with the true one:
the chamfer distance is the symmetric mean, in px, of the distance from each line pixel of
one frame to the nearest line pixel of the other (distance transforms). Line pixels are
pixels whose darkest channel is below a threshold, the same for every method and for the
truth: 160 on the synthetic cases (black lines; a 50 % blend of a line still counts, which
is fair to the cross-fade), 200 on the real ATD triplets (light grey pencil lines).

Methods, all in the same run on the same pairs:

* ``crossfade``: the average of the two keys;
* ``flow``: OpenCV DIS optical flow (medium preset) both ways, each key warped halfway
  along its flow and the two averaged;
* ``linear``: nakawari's stroke tracks, vertex positions blended directly, strokes drawn;
* ``default``: nakawari's defaults (``interp="motion"``, renderer ``"warp"``): strokes
  follow their areas' motion on arcs, and the keys' optical flow where it is consistent
  both ways; the keys' own pixels are moved along the tracks;
* ``motion+strokes``: the same tracks, strokes drawn anew (``--render strokes``);
* ``no flow``: the default without the flow (``plan_inbetween(..., flow=False)``): the
  areas' motion and the stroke correspondence alone.

The nakawari methods use the pipeline's defaults (labeling preset, matcher, unmatched
strokes fading). Speed: the time to build the tracks and render 10 inbetweens of a
1920x1080 pair, after the frames are analysed and matched, with each renderer.

Usage: ``python benchmarks/bench_inbetween.py [--count 20] [--kinds ca,cb,cc,cd] [--no-real] [--no-write]``
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import cv2
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _report import DATA, update_section  # noqa: E402

from nakawari.inbetween import (  # noqa: E402
    DEFAULT_INTERP,
    DEFAULT_RENDER,
    frame_times,
    inbetween_frames,
    interpolate,
    plan_inbetween,
    render_frame,
    warp_frame,
)
from nakawari.io import read_image  # noqa: E402
from nakawari.match import DEFAULT_METHOD  # noqa: E402
from nakawari.pipeline import analyse_frame, correspond  # noqa: E402
from nakawari.synth import generate_case  # noqa: E402

METHODS = ("crossfade", "flow", "linear", "default", "motion+strokes", "no flow")
BASELINES = ("crossfade", "flow", "linear")
DEFAULT = "default"


def line_pixels(image: np.ndarray, threshold: int) -> np.ndarray:
    return image.min(axis=2) < threshold


def chamfer(generated: np.ndarray, truth: np.ndarray, threshold: int) -> float:
    """Symmetric mean distance in px between the line pixels of two frames."""
    g, t = line_pixels(generated, threshold), line_pixels(truth, threshold)
    if not g.any() or not t.any():
        return float("nan")
    dg = cv2.distanceTransform((~g).astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    dt = cv2.distanceTransform((~t).astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    return 0.5 * (float(dt[g].mean()) + float(dg[t].mean()))


def crossfade(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.rint((a.astype(np.float64) + b) / 2.0).astype(np.uint8)


def flow_middle(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """DIS flow both ways; each key warped halfway (backward, flow sampled at the target) and averaged."""
    ga, gb = cv2.cvtColor(a, cv2.COLOR_RGB2GRAY), cv2.cvtColor(b, cv2.COLOR_RGB2GRAY)
    dis = cv2.DISOpticalFlow_create(cv2.DISOPTICAL_FLOW_PRESET_MEDIUM)
    f_ab = dis.calc(ga, gb, None)  # (x, y) displacements, OpenCV convention
    f_ba = dis.calc(gb, ga, None)
    h, w = ga.shape
    xx, yy = np.meshgrid(np.arange(w, dtype=np.float32), np.arange(h, dtype=np.float32))

    def warp(img: np.ndarray, flow: np.ndarray) -> np.ndarray:
        # I_mid(x) ~ I(x - 0.5 F(x)) with the flow pointing from img towards the other key
        return cv2.remap(img, xx - 0.5 * flow[..., 0], yy - 0.5 * flow[..., 1], cv2.INTER_LINEAR,
                         borderMode=cv2.BORDER_REPLICATE)  # fmt: skip

    return crossfade(warp(a, f_ba * -1.0), warp(b, f_ab * -1.0))


def nakawari_middles(a: np.ndarray, b: np.ndarray) -> tuple[dict[str, np.ndarray], dict[str, int]]:
    fa, fb = analyse_frame(a), analyse_frame(b)
    corr = correspond(fa, fb, method=DEFAULT_METHOD)
    out = {}
    lin = plan_inbetween(fa, fb, corr, interp="linear")
    out["linear"] = render_frame(interpolate(lin, 0.5))
    plan = plan_inbetween(fa, fb, corr)  # the defaults
    out["default"] = inbetween_frames(plan, [0.5])[0][1]
    out["motion+strokes"] = render_frame(interpolate(plan, 0.5))
    out["no flow"] = warp_frame(plan_inbetween(fa, fb, corr, flow=False), 0.5)
    followed = np.concatenate([tr.flow for tr in plan.tracks if tr.flow is not None] or [np.zeros(0)])
    n_vertices = sum(len(tr.points_a) for tr in plan.tracks)
    info = {
        "tracks": len(plan.tracks),
        "unmatched": len(plan.unmatched_a) + len(plan.unmatched_b),
        "flow_share": float(followed.sum() / max(n_vertices, 1)),
    }
    return out, info


def evaluate(a: np.ndarray, b: np.ndarray, truth: np.ndarray, threshold: int) -> tuple[dict[str, float], dict[str, int]]:
    frames, info = nakawari_middles(a, b)
    frames["crossfade"] = crossfade(a, b)
    frames["flow"] = flow_middle(a, b)
    return {m: chamfer(frames[m], truth, threshold) for m in METHODS}, info


def speed(repeats: int = 5) -> dict[str, tuple[float, float, float, float]]:
    """Medians over ``repeats`` runs on a 1920x1080 pair, per renderer: (plan s, 10 frames s,
    total wall s, total CPU s of this process). CPU time is what the work costs when the
    machine is shared."""
    case = generate_case("cb", seed=0, size=(1080, 1920))
    fa, fb = analyse_frame(case.a), analyse_frame(case.b)
    corr = correspond(fa, fb, method=DEFAULT_METHOD)
    times = frame_times(count=10)
    out = {}
    for render in (DEFAULT_RENDER, "strokes"):
        rows = []
        for _ in range(repeats):
            c0 = time.process_time()
            t0 = time.perf_counter()
            plan = plan_inbetween(fa, fb, corr)
            t1 = time.perf_counter()
            inbetween_frames(plan, times, render=render)
            t2 = time.perf_counter()
            rows.append((t1 - t0, t2 - t1, t2 - t0, time.process_time() - c0))
        out[render] = tuple(float(np.median([r[k] for r in rows])) for k in range(4))
    return out


def _table(rows: dict[str, list[dict[str, float]]], stat) -> str:
    head = "| data | pairs | " + " | ".join(METHODS) + " |\n|---|---|" + "---|" * len(METHODS)
    lines = [head]
    for name, results in rows.items():
        if not results:
            continue
        values = {m: float(stat([r[m] for r in results])) for m in METHODS}
        best = min(values.values())
        cells = [f"**{values[m]:.3f}**" if f"{values[m]:.3f}" == f"{best:.3f}" else f"{values[m]:.3f}" for m in METHODS]
        lines.append(f"| {name} | {len(results)} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _wins(rows: dict[str, list[dict[str, float]]]) -> str:
    head = "| data | default beats every baseline | ... beats flow | ... beats linear | worst pair: default / best baseline |\n|---|---|---|---|---|"
    lines = [head]
    for name, results in rows.items():
        if not results:
            continue
        n = len(results)
        every = sum(1 for r in results if r[DEFAULT] < min(r[m] for m in BASELINES))
        flow = sum(1 for r in results if r[DEFAULT] < r["flow"])
        lin = sum(1 for r in results if r[DEFAULT] < r["linear"])
        worst = max(results, key=lambda r: r[DEFAULT] - min(r[m] for m in BASELINES))
        lines.append(f"| {name} | {every}/{n} | {flow}/{n} | {lin}/{n} | {worst[DEFAULT]:.3f} / {min(worst[m] for m in BASELINES):.3f} |")
    return "\n".join(lines)


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--count", type=int, default=20, help="synthetic cases per kind")
    p.add_argument("--kinds", default="ca,cb,cc,cd")
    p.add_argument("--size", default="720x960", help="HxW of the synthetic cases")
    p.add_argument("--no-real", action="store_true", help="skip the ATD triplets")
    p.add_argument("--no-write", action="store_true", help="print, do not update docs/benchmarks.md")
    args = p.parse_args()
    h, w = (int(v) for v in args.size.lower().split("x"))
    rows: dict[str, list[dict[str, float]]] = {}
    extra: dict[str, list[dict[str, int]]] = {}
    for kind in args.kinds.split(","):
        rows[kind], extra[kind] = [], []
        for seed in range(args.count):
            case = generate_case(kind, seed=seed, size=(h, w))
            res, info = evaluate(case.a, case.b, case.middle, 160)
            rows[kind].append(res)
            extra[kind].append(info)
            print(kind, seed, {m: round(v, 3) for m, v in res.items()}, info, flush=True)
    atd = DATA / "inbetween" / "atd"
    if not args.no_real and atd.is_dir():
        rows["atd (real)"], extra["atd (real)"] = [], []
        for clip in sorted(atd.iterdir()):
            if not (clip / "frame2.jpg").is_file():
                continue
            a, m, b = (read_image(clip / f"frame{k}.jpg") for k in (1, 2, 3))
            res, info = evaluate(a, b, m, 200)
            rows["atd (real)"].append(res)
            extra["atd (real)"].append(info)
            print(clip.name, {k: round(v, 3) for k, v in res.items()}, info, flush=True)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    timing = speed()
    load_after = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    for render, (plan_s, frames_s, total_s, cpu_s) in timing.items():
        print(f"speed 1920x1080 {render}: plan {plan_s:.3f} s, 10 frames {frames_s:.3f} s, total {total_s:.3f} s, cpu {cpu_s:.3f} s")
    unmatched = ", ".join(
        f"{k} {np.mean([x['unmatched'] for x in v]):.1f} of {np.mean([x['tracks'] for x in v]):.0f}"
        for k, v in extra.items() if v
    )  # fmt: skip
    share = ", ".join(f"{k} {100 * np.mean([x['flow_share'] for x in v]):.0f} %" for k, v in extra.items() if v)
    speed_rows = "\n".join(
        f"| {render}{' (default)' if render == DEFAULT_RENDER else ''} | {p_:.3f} | {f_:.3f} | **{t_:.3f}** | {c_:.3f} |"
        for render, (p_, f_, t_, c_) in timing.items()
    )
    body = f"""Chamfer distance in px between the generated and the true middle frame (lower is better;
bold = best of the row). Synthetic cases: `nakawari.synth.generate_case(kind,
seed=0..{args.count - 1}, size=({h}, {w}))`, line pixels darkest channel < 160. Real: the
`inbetween/atd` triplets (frame2 = truth), line pixels < 200. Matcher `{DEFAULT_METHOD}`, labeling
preset `default`, unmatched strokes fading. `default` is nakawari's default inbetween
(`interp="{DEFAULT_INTERP}"`, `render="{DEFAULT_RENDER}"`, the tracks following the optical flow where
it is consistent both ways); `motion+strokes` draws the same tracks as strokes; `no flow` is the
default without the flow. Baselines: crossfade, flow (DIS both ways, halfway warp), linear.

Mean over the pairs:

{_table(rows, np.nanmean)}

Median over the pairs:

{_table(rows, np.nanmedian)}

Pairs where the default is strictly better (lower distance) than the baselines:

{_wins(rows)}

Unmatched stroke tracks per pair (mean, of all tracks): {unmatched}. Share of the default's
track vertices whose end the optical flow decided: {share}.

Speed, 1920x1080 synthetic `cb` pair, after analysis and matching (median of 5 runs):
building the tracks (motions, optical flow, vertex correspondence), then interpolating and
rendering 10 inbetweens (target: total < 1 s).

| renderer | tracks s | 10 frames s | total s | CPU s of the process |
|---|---|---|---|---|
{speed_rows}

The machine is shared with other work: the 1-minute load average was {load:.1f} when the
timing started and {load_after:.1f} when it ended, on {os.cpu_count()} cores (above 1 per core,
the wall-clock times include waiting for a core; the CPU time does not).
"""
    if not args.no_write:
        update_section("inbetween", "Inbetweening: chamfer distance to the true middle frame, and speed", body)
    print(body)
    return 0


if __name__ == "__main__":
    sys.exit(main())
