"""``nakawari inbetween`` outputs: SVG ids, GIF/MP4 frames, spacing, errors, determinism."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from pathlib import Path

import imageio.v2 as iio2
import imageio.v3 as iio
import numpy as np
import pytest

from nakawari.cli import main
from nakawari.io import write_png
from nakawari.synth import generate_case

SVG = "{http://www.w3.org/2000/svg}"
H, W = 241, 320  # odd height: the MP4 is padded to even size


@pytest.fixture(scope="module")
def keys(tmp_path_factory) -> tuple[Path, Path]:
    d = tmp_path_factory.mktemp("keys")
    case = generate_case("cb", seed=1, size=(H, W))
    write_png(d / "a.png", case.a)
    write_png(d / "b.png", case.b)
    return d / "a.png", d / "b.png"


@pytest.fixture(scope="module")
def run(keys, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("run") / "out"
    assert main(["inbetween", str(keys[0]), str(keys[1]), "-o", str(out), "-n", "3", "-q"]) == 0
    return out


def _paths(svg: Path) -> dict[str, ET.Element]:
    root = ET.parse(svg).getroot()
    return {p.get("id"): p for p in root.iter(f"{SVG}path")}


def _vertices(path: ET.Element) -> int:
    return len(path.get("d").split(" "))


def test_writes_every_output(run):
    names = sorted(p.name for p in run.iterdir())
    assert names == sorted(
        [f"inbetween_0{k}.{ext}" for k in (1, 2, 3) for ext in ("png", "svg")]
        + ["strokes_a.svg", "strokes_b.svg", "animation.gif", "animation.mp4", "animation.svg", "inbetween.json"]
    )
    manifest = json.loads((run / "inbetween.json").read_text())
    assert [f["t"] for f in manifest["frames"]] == [0.25, 0.5, 0.75]
    assert iio.imread(run / "inbetween_01.png").shape[:2] == (H, W)
    assert set(manifest["unmatched"]) == {"a", "b"}


def test_matched_ids_agree_across_the_svgs(run):
    a, b = _paths(run / "strokes_a.svg"), _paths(run / "strokes_b.svg")
    matched = sorted(set(a) & set(b))
    assert len(matched) > 20
    for tid in matched:
        assert tid.startswith("s")
        assert a[tid].get("data-a") == b[tid].get("data-a") == tid[1:]
        assert _vertices(a[tid]) == _vertices(b[tid])  # vertex i corresponds to vertex i
    manifest = json.loads((run / "inbetween.json").read_text())
    assert not set(f"s{k}" for k in manifest["unmatched"]["a"]) & set(b)  # unmatched A strokes are not in B
    for name in ("inbetween_01.svg", "inbetween_02.svg", "inbetween_03.svg", "animation.svg"):
        paths = _paths(run / name)
        assert set(matched) <= set(paths), name
        for tid in matched:
            assert paths[tid].get("data-a") in (None, tid[1:])
    text = (run / "strokes_a.svg").read_text()
    assert "x = col, y = row" in text and 'data-coordinates="x=col y=row"' in text


def test_animated_svg_steps_through_keys_and_inbetweens(run):
    root = ET.parse(run / "animation.svg").getroot()
    path = next(root.iter(f"{SVG}path"))
    anim = [a for a in path.iter(f"{SVG}animate") if a.get("attributeName") == "d"][0]
    assert len(anim.get("values").split(";")) == 5  # A, 3 inbetweens, B
    assert anim.get("calcMode") == "discrete" and anim.get("repeatCount") == "indefinite"


def test_gif_and_mp4_have_the_right_frames_and_size(run):
    gif = iio.imread(run / "animation.gif", index=None)
    assert gif.shape[0] == 5 and gif.shape[1:3] == (H, W)
    reader = iio2.get_reader(run / "animation.mp4", format="FFMPEG")
    assert reader.count_frames() == 5
    frame = reader.get_data(0)
    reader.close()
    assert frame.shape[:2] == (H + 1, W)  # padded to even height for H.264


def test_twos_and_spacing_list(keys, tmp_path):
    out = tmp_path / "out"
    rc = main(["inbetween", str(keys[0]), str(keys[1]), "-o", str(out), "--spacing", "0,0.1,0.3,0.7,0.9,1",
               "--twos", "--render", "warp", "-q"])  # fmt: skip
    assert rc == 0
    manifest = json.loads((out / "inbetween.json").read_text())
    assert [f["t"] for f in manifest["frames"]] == [0.1, 0.3, 0.7, 0.9]
    assert sorted(p.name for p in out.glob("inbetween_*.png")) == [f"inbetween_0{k}.png" for k in (1, 2, 3, 4)]
    assert manifest["on"] == 2 and len(manifest["sequence"]) == 12 and manifest["render"] == "warp"
    reader = iio2.get_reader(out / "animation.mp4", format="FFMPEG")
    assert reader.count_frames() == 12  # 6 drawings on twos
    reader.close()
    gif = iio.imread(out / "animation.gif", index=None)
    assert gif.shape[0] == 6  # one GIF frame per drawing, held twice as long
    meta = iio.immeta(out / "animation.gif", index=0)
    assert meta["duration"] == pytest.approx(80, abs=10)
    # a later run with fewer frames leaves no stale frame files
    assert main(["inbetween", str(keys[0]), str(keys[1]), "-o", str(out), "-n", "1", "-q"]) == 0
    assert sorted(p.name for p in out.glob("inbetween_*")) == ["inbetween_01.png", "inbetween_01.svg"]


def test_same_bytes_twice(keys, run, tmp_path):
    out = tmp_path / "again"
    assert main(["inbetween", str(keys[0]), str(keys[1]), "-o", str(out), "-n", "3", "-q"]) == 0
    for name in ("inbetween_01.png", "inbetween_02.svg", "strokes_a.svg", "strokes_b.svg", "animation.svg", "animation.gif"):
        assert (out / name).read_bytes() == (run / name).read_bytes(), name


@pytest.mark.parametrize(
    "extra, message",
    [
        (["-n", "0"], "-n: expected an int in 1..999, got 0"),
        (["-n", "two"], "-n: expected a whole number of inbetweens"),
        (["--spacing", "0,0.5,0.4,1"], "--spacing: expected strictly increasing values"),
        (["--spacing", "0,x,1"], "--spacing: expected comma-separated numbers"),
        (["--spacing", "0.5", "-n", "3"], "-n: expected no count together with a spacing list"),
        (["--spacing", "0.5", "--ease", "in"], "--ease: expected 'none' with a spacing list"),
        (["--ease", "fast"], "--ease: expected one of none, in, out, in-out, got 'fast'"),
        (["--interp", "cubic"], "--interp: expected one of motion, linear, got 'cubic'"),
        (["--unmatched", "blink"], "--unmatched: expected one of fade, hold, hide, got 'blink'"),
        (["--method", "magic"], "--method: expected one of"),
        (["--fps", "0"], "--fps: expected 1..120"),
        (["--render", "paint"], "--render: expected one of strokes, warp, got 'paint'"),
    ],
)
def test_bad_options_fail_cleanly(keys, tmp_path, capsys, extra, message):
    out = tmp_path / "out"
    rc = main(["inbetween", str(keys[0]), str(keys[1]), "-o", str(out), *extra])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2
    assert len(err) == 1 and err[0].startswith("nakawari: error: ") and message in err[0], err
    assert not out.exists()


def test_bad_input_fails_cleanly(keys, tmp_path, capsys):
    small = tmp_path / "small.png"
    write_png(small, np.full((50, 60, 3), 255, np.uint8))
    for a, b, message in ((tmp_path / "missing.png", keys[1], "missing.png"), (keys[0], small, "expected the size of")):
        out = tmp_path / "out"
        assert main(["inbetween", str(a), str(b), "-o", str(out)]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and message in err[0], err
        assert not out.exists()


def test_saved_corrections_are_honoured(keys, run, tmp_path):
    out = tmp_path / "corrected"
    assert main(["match", str(keys[0]), str(keys[1]), "-o", str(out), "-q"]) == 0
    doc = json.loads((out / "correspondence.json").read_text())
    area = next(r["a"] for r in doc["region_matches"] if r["a"] != 1)
    doc["corrections"]["unmatched_a"] = [area]
    (out / "correspondence.json").write_text(json.dumps(doc))
    assert main(["inbetween", str(keys[0]), str(keys[1]), "-o", str(out), "-n", "3", "-q"]) == 0
    bounding = {s["id"] for s in doc["strokes"]["a"] if area in s["regions"]}
    manifest = json.loads((out / "inbetween.json").read_text())
    before = json.loads((run / "inbetween.json").read_text())
    assert bounding & set(manifest["unmatched"]["a"]) - set(before["unmatched"]["a"])
