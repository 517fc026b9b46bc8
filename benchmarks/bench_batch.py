"""Throughput of ``nakawari batch``: pairs per minute on a synthetic cut, 1 and 2 workers.

    python benchmarks/bench_batch.py                 # writes the "batch" section of docs/benchmarks.md
    python benchmarks/bench_batch.py --keys 6 --size 540x960 --no-report

The cut is one synthetic character moving through ``--keys`` evenly spaced poses
(``nakawari.batch._synthcut.synthetic_cut(kind="cb", seed=7)``; 20 keyframes at 1920x1080
by default), written as PNGs to a temporary folder. Each configuration runs in a fresh
subprocess of this script into a fresh OUT: the whole batch (plan, pairs, report,
sequence and sequence.mp4) with the default options (3 inbetweens per pair, matcher
``motion``). "Pairs" is the wall time from the start of the run until the last pair's
result arrives (it includes starting the worker processes); the sequence is the rest.
The outputs of all configurations are compared file by file.
"""

from __future__ import annotations

import argparse
import hashlib
import io
import json
import os
import resource
import shutil
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

SEED = 7
ROOT = Path(__file__).resolve().parents[1]


def _rss_mb(who: int) -> float:
    return resource.getrusage(who).ru_maxrss / 1024.0  # KiB on Linux


def child(keys: str, out: str, workers: int, count: int) -> None:
    """Run one batch and print one JSON line of timings."""
    import nakawari
    from nakawari.batch import PairOptions, prepare_batch, run_batch
    from nakawari.inbetween import frame_times

    base = _rss_mb(resource.RUSAGE_SELF)
    t0 = time.perf_counter()
    plan = prepare_batch(keys, out, options=PairOptions(times=tuple(frame_times(count=count).tolist())))
    seen: list[tuple[float, float, str]] = []
    report = run_batch(plan, workers=workers, on_result=lambda r: seen.append((time.perf_counter(), r.seconds, r.status)))
    t_end = time.perf_counter()
    pairs_done = max((t for t, _, _ in seen), default=t0)
    print(json.dumps({
        "pairs": len(seen),
        "failed": sum(1 for *_, s in seen if s != "done"),
        "pairs_s": pairs_done - t0,
        "sequence_s": t_end - pairs_done,
        "total_s": t_end - t0,
        "mean_pair_s": sum(s for _, s, _ in seen) / max(1, len(seen)),
        "skipped": report["summary"]["skipped"],
        "frames": report["sequence"]["frames"],
        "rss_self_mb": _rss_mb(resource.RUSAGE_SELF),
        "rss_children_mb": _rss_mb(resource.RUSAGE_CHILDREN),
        "rss_imports_mb": base,
        "nakawari": nakawari.__file__,
    }))  # fmt: skip


def _cpu_busy_s() -> float:
    """CPU-seconds the whole machine has spent busy since boot (from /proc/stat)."""
    with open("/proc/stat", encoding="ascii") as f:
        fields = [int(x) for x in f.readline().split()[1:]]
    user, nice, system, _idle, _iowait, irq, softirq, steal = (fields + [0] * 8)[:8]
    return (user + nice + system + irq + softirq + steal) / os.sysconf("SC_CLK_TCK")


def _ours_s() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _snapshot(tmp: Path) -> tuple[Path, str]:
    """``src/nakawari`` of the committed HEAD extracted under ``tmp``, and what it is."""
    try:
        head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True,
                              check=True).stdout.strip()  # fmt: skip
        archive = subprocess.run(["git", "archive", "--format=tar", "HEAD", "src/nakawari"], cwd=ROOT,
                                 capture_output=True, check=True).stdout  # fmt: skip
    except (OSError, subprocess.CalledProcessError):
        shutil.copytree(ROOT / "src" / "nakawari", tmp / "src" / "nakawari", ignore=shutil.ignore_patterns("__pycache__"))
        return tmp / "src", "a copy of the working tree's `src/` (git unavailable)"
    with tarfile.open(fileobj=io.BytesIO(archive)) as tar:
        tar.extractall(tmp, filter="data")
    return tmp / "src", f"`src/` of commit {head} exactly (`git archive`; uncommitted changes in the working tree left out)"


def _digest(root: Path) -> dict[str, str]:
    return {
        p.relative_to(root).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(root.rglob("*"))
        if p.is_file()
    }


def _make_cut(keys: Path, n: int, size: tuple[int, int], env: dict[str, str]) -> float:
    code = (
        "import sys; from nakawari.batch._synthcut import synthetic_cut; from nakawari.io import write_png\n"
        f"for k, f in enumerate(synthetic_cut({n}, seed={SEED}, kind='cb', size={size!r}), start=1):\n"
        f"    write_png(sys.argv[1] + f'/key{{k:03d}}.png', f)\n"
    )
    t = time.perf_counter()
    subprocess.run([sys.executable, "-c", code, str(keys)], check=True, env=env)
    return time.perf_counter() - t


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--keys", type=int, default=20, help="keyframes in the cut (default 20)")
    ap.add_argument("--size", default="1080x1920", help="HEIGHTxWIDTH (default 1080x1920)")
    ap.add_argument("--workers", default="1,2", help="comma list of worker counts (default 1,2)")
    ap.add_argument("-n", dest="count", type=int, default=3, help="inbetweens per pair (default 3)")
    ap.add_argument("--no-report", action="store_true", help="print only; leave docs/benchmarks.md alone")
    ap.add_argument("--child", nargs=4, metavar=("KEYS", "OUT", "WORKERS", "N"), help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        child(args.child[0], args.child[1], int(args.child[2]), int(args.child[3]))
        return
    h, w = (int(x) for x in args.size.lower().split("x"))
    counts = [int(x) for x in args.workers.split(",")]
    started = time.perf_counter()
    rows, digests = [], {}
    with tempfile.TemporaryDirectory(prefix="nakawari-bench-batch-") as tmp:
        # Every run imports one snapshot of src/ (the committed HEAD), so that edits made
        # meanwhile in the working tree (other engineers share it) cannot change the code.
        snapshot, code = _snapshot(Path(tmp))
        env = {**os.environ, "PYTHONPATH": str(snapshot)}
        keys = Path(tmp) / "keys"
        keys.mkdir()
        make_s = _make_cut(keys, args.keys, (h, w), env)
        print(f"cut: {args.keys} keyframes {w}x{h} in {make_s:.1f} s", file=sys.stderr)
        for k in counts:
            out = Path(tmp) / f"out{k}"
            load = os.getloadavg()[0]
            busy, ours, wall = _cpu_busy_s(), _ours_s(), time.perf_counter()
            cmd = [sys.executable, __file__, "--child", str(keys), str(out), str(k), str(args.count)]
            res = subprocess.run(cmd, check=True, capture_output=True, text=True, env=env)
            busy, ours, wall = _cpu_busy_s() - busy, _ours_s() - ours, time.perf_counter() - wall
            row = json.loads(res.stdout.strip().splitlines()[-1])
            if not row["nakawari"].startswith(str(snapshot)):
                raise RuntimeError(f"the run imported {row['nakawari']}, not the snapshot in {snapshot}")
            row.update(workers=k, load_before=load, load_after=os.getloadavg()[0],
                       cpu_ours=ours / wall, cpu_other=max(0.0, busy - ours) / ((os.cpu_count() or 1) * wall))  # fmt: skip
            rows.append(row)
            digests[k] = _digest(out)
            print(f"workers {k}: {row}", file=sys.stderr)
        out = Path(tmp) / f"out{counts[0]}"
        size_mb = sum(p.stat().st_size for p in out.rglob("*") if p.is_file()) / 1e6
        cmd = [sys.executable, __file__, "--child", str(keys), str(out), "1", str(args.count)]
        rerun = json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True, env=env).stdout.strip().splitlines()[-1])
        print(f"rerun: {rerun}", file=sys.stderr)
    same = all(d == digests[counts[0]] for d in digests.values())
    others = [r["cpu_other"] for r in rows]
    table = [
        "| workers | pairs | pairs phase (s) | pairs/min | s per pair in its worker | sequence + report (s) | total (s) "
        "| pairs/min incl. sequence | peak RSS, batch process (MB) | peak RSS, largest child (MB) | cores used by the run | CPU used by others |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        table.append(
            f"| {r['workers']} | {r['pairs']} | {r['pairs_s']:.1f} | {60 * r['pairs'] / r['pairs_s']:.2f} "
            f"| {r['mean_pair_s']:.1f} | {r['sequence_s']:.1f} | {r['total_s']:.1f} "
            f"| {60 * r['pairs'] / r['total_s']:.2f} | {r['rss_self_mb']:.0f} | {r['rss_children_mb']:.0f} | {r['cpu_ours']:.2f} | {100 * r['cpu_other']:.0f} % |"
        )
    failed = sum(r["failed"] for r in rows)
    shared = max(others) > 0.05
    body = "\n".join([
        f"A synthetic cut of {args.keys} keyframes at {w}x{h} ({args.keys - 1} consecutive pairs, one character "
        f"moving through evenly spaced poses, `synthetic_cut(kind=\"cb\", seed={SEED})`), {args.count} inbetweens "
        f"per pair, default options; {rows[0]['frames']} sequence frames. Each configuration ran once, in a fresh "
        "subprocess, into a fresh OUT. *Pairs phase*: wall time from the start of the run to the last pair's "
        "result, including starting the worker processes; *s per pair in its worker*: mean wall time of one "
        "pair job; *sequence + report*: assembling `OUT/sequence/`, encoding `sequence.mp4` and writing the "
        f"report. Code measured: {code}, the same for every run. Peak RSS (`ru_maxrss`): of the batch process, in which the pairs run with 1 worker, and of its "
        "largest child process: the worker processes with 2, and the ffmpeg encoders that imageio-ffmpeg starts "
        "for `animation.mp4` and `sequence.mp4` (with 1 worker, these are its only children).",
        "",
        *table,
        "",
        f"Outputs of all configurations identical byte for byte: {'yes' if same else 'NO'}. "
        f"Failed pairs: {failed}. OUT holds {size_mb:.0f} MB ({size_mb / rows[0]['pairs']:.1f} MB per pair, "
        "sequence included). A rerun on the finished OUT (every pair complete: keyframes, options, corrections "
        f"and every output file hashed again) skipped {rerun['skipped']} pairs and took {rerun['total_s']:.1f} s.",
        "",
        "*Cores used by the run*: its CPU time (`RUSAGE_CHILDREN` of this script) over its wall time. "
        "*CPU used by others*: the share of the machine's CPU time (all cores, over the run's wall time) spent "
        "by processes other than this benchmark's, from `/proc/stat` less the run's own `RUSAGE_CHILDREN`. "
        + (f"The machine was shared with other engineers' work (up to {100 * max(others):.0f} % of its CPU), so "
           "these figures are slower than on a quiet machine, the 2-worker figure most of all, since 2 workers "
           "need both cores." if shared else "The machine was otherwise quiet."),
        "",
        f"Run time: {time.perf_counter() - started:.0f} s (making the cut: {make_s:.0f} s).",
    ])  # fmt: skip
    print(body)
    if failed or not same:
        sys.exit("bench_batch: some pairs failed or the outputs differ; docs/benchmarks.md left alone")
    if not args.no_report:
        from _report import update_section

        update_section("batch", "Batch throughput (nakawari batch)", body)


if __name__ == "__main__":
    main()
