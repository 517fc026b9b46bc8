"""nakawari batch: plan, manifests, resuming, bad pairs, and the same bytes serially, on 2
local processes and on a Dask LocalCluster.

The cut is one synthetic character in 6 poses (180x240), keyframes named k8 ... k13 so that
natural order differs from code-point order; every run makes 2 inbetweens per pair.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from nakawari import io as nio
from nakawari.batch import (
    Pair,
    PairOptions,
    consecutive_pairs,
    natural_key,
    pairs_from_rows,
    sequence_slots,
    stale_reason,
)
from nakawari.batch._synthcut import synthetic_cut
from nakawari.cli import main
from nakawari.io import _batch as bio

KEYS = [f"k{n}.png" for n in range(8, 14)]
PAIRS = [f"k{n}__k{n + 1}" for n in range(8, 13)]
ARGS = ["-n", "2", "-q"]


# --------------------------------------------------------------------------- helpers


def _tree(root: Path) -> dict[str, bytes]:
    return {p.relative_to(root).as_posix(): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


def _stamps(root: Path) -> dict[str, tuple[int, int]]:
    return {p.relative_to(root).as_posix(): (p.stat().st_ino, p.stat().st_mtime_ns) for p in root.rglob("*") if p.is_file()}


def _report(out: Path) -> dict:
    return json.loads((out / "report.json").read_text())


def _statuses(out: Path) -> dict[str, str]:
    return {r["pair"]: r["status"] for r in _report(out)["pairs"]}


def _same_trees(a: Path, b: Path) -> None:
    ta, tb = _tree(a), _tree(b)
    assert sorted(ta) == sorted(tb)
    different = [name for name in ta if ta[name] != tb[name]]
    assert different == []


@pytest.fixture(scope="module")
def cut(tmp_path_factory) -> Path:
    keys = tmp_path_factory.mktemp("keys")
    for name, frame in zip(KEYS, synthetic_cut(6, seed=2, size=(180, 240)), strict=True):
        nio.write_png(keys / name, frame)
    return keys


@pytest.fixture(scope="module")
def serial(cut, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("serial") / "out"
    assert main(["batch", str(cut), "-o", str(out), "--workers", "1", *ARGS]) == 0
    return out


@pytest.fixture
def copy_of_serial(serial, tmp_path) -> Path:
    out = tmp_path / "out"
    shutil.copytree(serial, out)
    return out


# --------------------------------------------------------------------------- plan


def test_natural_order_and_pair_names():
    names = ["k10.png", "k9.png", "K8.png", "k11.png"]
    assert sorted(names, key=natural_key) == ["K8.png", "k9.png", "k10.png", "k11.png"]
    assert [p.name for p in consecutive_pairs(names)] == ["K8__k9", "k9__k10", "k10__k11"]
    with pytest.raises(ValueError, match="at least 2 image files, got 1"):
        consecutive_pairs(["a.png"])
    with pytest.raises(ValueError, match="differ before the suffix.*k1.jpg, k1.png"):
        consecutive_pairs(["k1.png", "k1.jpg", "k2.png"])


def test_pairs_rows_are_checked():
    known = ["a.png", "b.png", "c.png"]
    assert pairs_from_rows([("line 1", ["c.png", "a.png"])], known) == (Pair("c.png", "a.png"),)
    bad = {
        "expected two keyframe names": [("line 2", ["a.png"])],
        "image file in KEYS_DIR, got 'x.png'": [("line 1", ["a.png", "x.png"])],
        "two different keyframes": [("item 1", ["a.png", "a.png"])],
        r"each pair once, got a__b again \(first at line 1\)": [("line 1", ["a.png", "b.png"]), ("line 3", ["a.png", "b.png"])],
        "at least one pair": [],
    }
    for message, rows in bad.items():
        with pytest.raises(ValueError, match=message):
            pairs_from_rows(rows, known)


def test_pairs_files_csv_and_json(tmp_path):
    csv = tmp_path / "p.csv"
    csv.write_text("a,b\n# comment\n\nk1.png, k2.png\nk3.png,k1.png\n")
    assert bio.read_pairs_file(csv) == [("line 4", ["k1.png", "k2.png"]), ("line 5", ["k3.png", "k1.png"])]
    js = tmp_path / "p.json"
    js.write_text(json.dumps({"pairs": [["k1.png", "k2.png"], {"a": "k2.png", "b": "k3.png"}]}))
    assert bio.read_pairs_file(js) == [("item 1", ["k1.png", "k2.png"]), ("item 2", ["k2.png", "k3.png"])]
    js.write_text("[[1, 2]]")
    with pytest.raises(nio.InputError, match=r"p.json: item 1: expected \[a, b\]"):
        bio.read_pairs_file(js)
    (tmp_path / "p.txt").write_text("a,b")
    with pytest.raises(nio.InputError, match="expected a .csv or .json pairs file"):
        bio.read_pairs_file(tmp_path / "p.txt")


def test_sequence_slots_follow_the_pairs():
    slots = sequence_slots([Pair("k1.png", "k2.png"), Pair("k2.png", "k3.png"), Pair("k7.png", "k9.png")], 2)
    shown = [s.key or f"{s.pair}/{s.index}" for s in slots]
    assert shown == ["k1.png", "k1__k2/1", "k1__k2/2", "k2.png", "k2__k3/1", "k2__k3/2", "k3.png",
                     "k7.png", "k7__k9/1", "k7__k9/2", "k9.png"]  # fmt: skip


def test_options_are_validated():
    with pytest.raises(ValueError, match="times: expected increasing times"):
        PairOptions(times=(0.5, 0.25))
    with pytest.raises(ValueError, match="method: expected one of"):
        PairOptions(times=(0.5,), method="nope")


def test_synthetic_cut_runs_from_pose_a_to_pose_b():
    from nakawari.synth import generate_case

    frames = synthetic_cut(3, seed=4, size=(96, 128))
    case = generate_case("cb", seed=4, size=(96, 128))
    assert np.array_equal(frames[0], case.a) and np.array_equal(frames[1], case.middle)
    assert np.array_equal(frames[2], case.b)


def test_streamed_mp4_is_the_same_bytes_as_encode_mp4(tmp_path):
    from nakawari.export._animation import encode_mp4

    rng = np.random.default_rng(0)
    frames = [rng.integers(0, 256, (15, 21, 3), dtype=np.uint8) for _ in range(4)]
    bio.write_mp4_stream(tmp_path / "s.mp4", iter(frames), size=(15, 21), fps=12)
    assert (tmp_path / "s.mp4").read_bytes() == encode_mp4(frames, fps=12)
    assert [p.name for p in tmp_path.iterdir()] == ["s.mp4"]


# --------------------------------------------------------------------------- a run


def test_serial_run_writes_pairs_sequence_and_report(cut, serial):
    assert sorted(p.name for p in serial.iterdir()) == sorted([*PAIRS, "report.json", "sequence", "sequence.json", "sequence.mp4"])
    report = _report(serial)
    assert report["finished"] is True
    assert report["summary"] == {"pairs": 5, "done": 5, "skipped": 0, "failed": 0, "pending": 0}
    assert [(r["pair"], r["a"], r["b"], r["status"], r["reason"]) for r in report["pairs"]] == [
        (name, f"k{n}.png", f"k{n + 1}.png", "done", "new") for name, n in zip(PAIRS, range(8, 13))
    ]
    manifest = json.loads((serial / "k8__k9" / "batch.json").read_text())
    assert manifest["keys"]["a"] == {"name": "k8.png", "sha256": nio.file_sha256(cut / "k8.png")}
    assert manifest["frames"] == ["inbetween_01.png", "inbetween_02.png"]
    for name, sha in manifest["outputs"].items():
        assert nio.file_sha256(serial / "k8__k9" / name) == sha
    # the sequence: 6 keys and 2 inbetweens per pair, in frame order
    listing = json.loads((serial / "sequence.json").read_text())
    assert len(listing["frames"]) == 16 == len(list((serial / "sequence").iterdir()))
    assert [r["source"] for r in listing["frames"][:4]] == ["k8.png", f"k8__k9/{manifest['frames'][0]}", f"k8__k9/{manifest['frames'][1]}", "k9.png"]
    assert np.array_equal(nio.read_image(serial / "sequence" / "0001.png"), nio.read_image(cut / "k8.png"))
    assert (serial / "sequence" / "0002.png").read_bytes() == (serial / "k8__k9" / manifest["frames"][0]).read_bytes()
    assert listing["movie"]["frames"] == 16 and listing["movie"]["sha256"] == nio.file_sha256(serial / "sequence.mp4")


def test_pair_folder_is_what_match_and_inbetween_write(cut, serial, tmp_path):
    a, b = str(cut / "k10.png"), str(cut / "k11.png")
    out = tmp_path / "pair"
    assert main(["match", a, b, "-o", str(out), "-q"]) == 0
    assert main(["inbetween", a, b, "-o", str(out), "-n", "2", "-q"]) == 0
    batch = _tree(serial / "k10__k11")
    del batch["batch.json"]
    assert batch == _tree(out)


def test_two_local_workers_give_the_same_bytes(cut, serial, tmp_path):
    out = tmp_path / "out"
    assert main(["batch", str(cut), "-o", str(out), "--workers", "2", *ARGS]) == 0
    _same_trees(serial, out)


def test_dask_cluster_gives_the_same_bytes(cut, serial, tmp_path):
    distributed = pytest.importorskip("distributed")
    out = tmp_path / "out"
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        assert main(["batch", str(cut), "-o", str(out), "--scheduler", cluster.scheduler_address, *ARGS]) == 0
    _same_trees(serial, out)


def test_rerun_skips_complete_pairs_and_touches_nothing(cut, copy_of_serial):
    out = copy_of_serial
    before = _stamps(out)
    assert main(["batch", str(cut), "-o", str(out), *ARGS]) == 0
    assert set(_statuses(out).values()) == {"skipped"}
    after = _stamps(out)
    del before["report.json"], after["report.json"]
    assert after == before


def test_killed_run_resumes_with_nothing_lost_or_redone(cut, serial, tmp_path):
    out = tmp_path / "out"
    script = "import sys; from nakawari.cli import main; sys.exit(main(sys.argv[1:]))"
    cmd = [sys.executable, "-c", script, "batch", str(cut), "-o", str(out), "--workers", "1", *ARGS]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        while not list(out.glob("*/batch.json")) and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.01)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
        _, err = proc.communicate()
    assert proc.returncode == -signal.SIGKILL, err.decode()
    complete = sorted(p.parent.name for p in out.glob("*/batch.json"))
    assert 1 <= len(complete) < len(PAIRS)
    before = _stamps(out)
    assert main(["batch", str(cut), "-o", str(out), *ARGS]) == 0
    statuses = _statuses(out)
    assert {n for n, s in statuses.items() if s == "skipped"} == set(complete)
    assert {n for n, s in statuses.items() if s == "done"} == set(PAIRS) - set(complete)
    after = _stamps(out)
    for name, stamp in before.items():  # the complete pairs' files are untouched
        if name.split("/")[0] in complete:
            assert after[name] == stamp, name
    kept = _tree(out)
    reference = _tree(serial)
    assert sorted(kept) == sorted(reference)
    assert [n for n in kept if kept[n] != reference[n]] == ["report.json"]


def test_saved_corrections_are_honoured_and_redo_their_pair(cut, copy_of_serial):
    out = copy_of_serial
    path = out / "k11__k12" / "correspondence.json"
    doc = json.loads(path.read_text())
    area = next(m["a"] for m in doc["region_matches"] if m["a"] != 1 and m["source"] == "auto")
    doc["corrections"]["unmatched_a"] = [area]  # what the UI saves: a correction in the pair's folder
    nio.write_text_atomic(path, json.dumps(doc, indent=1) + "\n")
    assert main(["batch", str(cut), "-o", str(out), *ARGS]) == 0
    rows = {r["pair"]: r for r in _report(out)["pairs"]}
    assert rows["k11__k12"]["status"] == "done" and rows["k11__k12"]["reason"] == "corrections changed"
    assert all(r["status"] == "skipped" for n, r in rows.items() if n != "k11__k12")
    redone = json.loads(path.read_text())
    assert redone["corrections"]["unmatched_a"] == [area]
    assert area in redone["unmatched"]["a"] and all(m["a"] != area for m in redone["region_matches"])
    assert main(["batch", str(cut), "-o", str(out), *ARGS]) == 0
    assert set(_statuses(out).values()) == {"skipped"}


def test_a_correction_made_in_the_ui_redoes_its_pair(cut, copy_of_serial):
    from nakawari.web._project import open_project

    out = copy_of_serial
    folder = out / "k9__k10"
    session = open_project(None, None, folder, background=False)  # `nakawari ui -o OUT/k9__k10`
    session.flush()
    assert main(["batch", str(cut), "-o", str(out), *ARGS]) == 0  # opening the project changes nothing
    assert set(_statuses(out).values()) == {"skipped"}
    area = int(session.result.matching.pairs[1, 0])
    session.no_match("a", area)
    session.flush()
    assert main(["batch", str(cut), "-o", str(out), *ARGS]) == 0
    rows = {r["pair"]: r for r in _report(out)["pairs"]}
    assert (rows["k9__k10"]["status"], rows["k9__k10"]["reason"]) == ("done", "corrections changed")
    doc = json.loads((folder / "correspondence.json").read_text())
    assert area in doc["corrections"]["unmatched_a"] and area in doc["unmatched"]["a"]
    assert (folder / "ui_state.json").is_file()  # the UI's own file is left alone


def test_stale_reasons(cut, copy_of_serial):
    out = copy_of_serial
    folder = out / "k9__k10"
    sha = {"a": nio.file_sha256(cut / "k9.png"), "b": nio.file_sha256(cut / "k10.png")}
    options = _report(out)["options"]
    assert stale_reason(folder, key_sha=sha, options=options) is None
    assert stale_reason(folder, key_sha={**sha, "b": "0" * 64}, options=options) == "keyframe b changed"
    assert stale_reason(folder, key_sha={**sha, "a": None}, options=options) == "keyframe a changed"
    assert stale_reason(folder, key_sha=sha, options={**options, "fps": 12.0}) == "options changed"
    (folder / "strokes.png").write_bytes(b"x")
    assert stale_reason(folder, key_sha=sha, options=options) == "output changed: strokes.png"
    (folder / "inbetween.json").unlink()
    assert stale_reason(folder, key_sha=sha, options=options) == "output missing: inbetween.json"
    (folder / "batch.json").write_text("{")
    assert stale_reason(folder, key_sha=sha, options=options) == "new"
    (folder / "batch.json").write_text("[]")
    assert stale_reason(folder, key_sha=sha, options=options) == "manifest unreadable"
    # a rerun with other options redoes every pair
    assert main(["batch", str(cut), "-o", str(out), "-n", "2", "--fps", "12", "-q", "--pairs", str(_pairs(out, "k8.png,k9.png"))]) == 0
    assert _report(out)["pairs"][0]["reason"] == "options changed"


def _pairs(where: Path, *rows: str) -> Path:
    path = where.parent / "pairs.csv"
    path.write_text("a,b\n" + "\n".join(rows) + "\n")
    return path


def test_pairs_file_runs_the_listed_pairs(cut, serial, tmp_path):
    out = tmp_path / "out"
    pairs = tmp_path / "pairs.json"
    pairs.write_text(json.dumps([["k8.png", "k9.png"], {"a": "k11.png", "b": "k13.png"}]))
    assert main(["batch", str(cut), "-o", str(out), "--pairs", str(pairs), *ARGS]) == 0
    assert sorted(p.name for p in out.iterdir() if p.is_dir()) == ["k11__k13", "k8__k9", "sequence"]
    assert _tree(out / "k8__k9") == _tree(serial / "k8__k9")
    listing = json.loads((out / "sequence.json").read_text())
    assert [r["source"].split("/")[0] for r in listing["frames"]] == [
        "k8.png", "k8__k9", "k8__k9", "k9.png", "k11.png", "k11__k13", "k11__k13", "k13.png"
    ]


def test_bad_pairs_are_recorded_and_the_batch_goes_on(cut, tmp_path, capsys):
    keys = tmp_path / "keys"
    keys.mkdir()
    shutil.copy(cut / "k8.png", keys / "s1.png")
    shutil.copy(cut / "k9.png", keys / "s2.png")
    (keys / "s3.png").write_bytes(b"not a png")
    nio.write_png(keys / "s4.png", np.full((180, 240, 3), 255, np.uint8))  # no lines, no closed areas
    shutil.copy(cut / "k10.png", keys / "s5.png")
    out = tmp_path / "out"
    assert main(["batch", str(keys), "-o", str(out), "-n", "1", "--workers", "1"]) == 1
    err = capsys.readouterr().err
    assert "failed s2__s3:" in err and "Traceback" not in err
    rows = {r["pair"]: r for r in _report(out)["pairs"]}
    assert [rows[n]["status"] for n in ("s1__s2", "s2__s3", "s3__s4", "s4__s5")] == ["done", "failed", "failed", "failed"]
    assert "s3.png: not a readable image" in rows["s2__s3"]["error"]
    assert "s4.png: image: no line pixels" in rows["s4__s5"]["error"]
    assert _report(out)["summary"]["failed"] == 3
    listing = json.loads((out / "sequence.json").read_text())
    shown = [(r["source"].split("/")[0], "missing" in r) for r in listing["frames"]]
    assert shown == [("s1.png", False), ("s1__s2", False), ("s2.png", False), ("s2.png", True), ("s2.png", True),
                     ("s2.png", True), ("s4.png", False), ("s4.png", True), ("s5.png", False)]  # fmt: skip
    assert (out / "sequence" / "0004.png").read_bytes() == (out / "sequence" / "0003.png").read_bytes()
    # a rerun retries the failed pairs only
    assert main(["batch", str(keys), "-o", str(out), "-n", "1", "-q"]) == 1
    assert _statuses(out) == {"s1__s2": "skipped", "s2__s3": "failed", "s3__s4": "failed", "s4__s5": "failed"}


# --------------------------------------------------------------------------- bad command lines


def test_bad_command_lines_exit_2_and_write_nothing(cut, tmp_path, capsys):
    out = tmp_path / "out"
    one = tmp_path / "one"
    one.mkdir()
    shutil.copy(cut / "k8.png", one / "k8.png")
    bad_csv = tmp_path / "bad.csv"
    bad_csv.write_text("k8.png,nope.png\n")
    cases = {
        "no such folder": [str(tmp_path / "missing"), "-o", str(out)],
        "at least 2 image files, got 1": [str(one), "-o", str(out)],
        "bad.csv: line 1: expected the name of an image file in KEYS_DIR, got 'nope.png'": [str(cut), "-o", str(out), "--pairs", str(bad_csv)],
        "pairs.json: no such file": [str(cut), "-o", str(out), "--pairs", str(tmp_path / "pairs.json")],
        "--workers: expected a whole number of processes >= 1, got '0'": [str(cut), "-o", str(out), "--workers", "0"],
        "--workers: expected no --workers with --scheduler": [str(cut), "-o", str(out), "--workers", "2", "--scheduler", "tcp://127.0.0.1:9"],
        "-n: expected a whole number": [str(cut), "-o", str(out), "-n", "x"],
        "--scheduler: cannot reach a Dask scheduler at tcp://127.0.0.1:9": [str(cut), "-o", str(out), "--scheduler", "tcp://127.0.0.1:9", "--connect-timeout", "0.5"],
    }  # fmt: skip
    for message, argv in cases.items():
        assert main(["batch", *argv, "-q"]) == 2, message
        err = capsys.readouterr().err
        assert err.startswith("nakawari: error: ") and message in err, (message, err)
        assert not out.exists(), message
