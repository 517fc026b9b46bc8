import json
from importlib import resources
from pathlib import Path

import jsonschema
import numpy as np
import pytest
from PIL import Image

from drawings import figure
from nakawari.cli import main
from nakawari.io import read_image, write_png


@pytest.fixture
def pair(tmp_path):
    a, b = tmp_path / "a.png", tmp_path / "b.png"
    write_png(a, figure())
    write_png(b, figure(6, 10))
    return a, b


def run(*args):
    return main([str(x) for x in args])


def schema():
    return json.loads(resources.files("nakawari").joinpath("correspondence.schema.json").read_text())


def test_match_writes_valid_outputs(pair, tmp_path):
    out = tmp_path / "out"
    assert run("match", *pair, "-o", out, "-q") == 0
    doc = json.loads((out / "correspondence.json").read_text())
    jsonschema.validate(doc, schema())
    assert doc["coordinates"].startswith("row-col")
    lab = np.asarray(Image.open(out / "labels_a.png"))
    assert lab.dtype == np.uint16 and lab.max() == len(doc["regions"]["a"])
    assert {r["id"] for r in doc["regions"]["a"]} == set(range(1, lab.max() + 1))
    assert len(doc["region_matches"]) == 6
    ids = [(m["a"], m["b"]) for m in doc["region_matches"]]
    assert len(set(ids)) == len(ids)
    for name in ("areas.png", "strokes.png"):
        im = read_image(out / name)
        assert im.shape[1] > 2 * 200
    assert len(doc["stroke_matches"]) >= 5


def test_match_is_deterministic(pair, tmp_path):
    for d in ("o1", "o2"):
        assert run("match", *pair, "-o", tmp_path / d, "-q") == 0
    for name in ("correspondence.json", "labels_a.png", "labels_b.png", "areas.png", "strokes.png"):
        assert (tmp_path / "o1" / name).read_bytes() == (tmp_path / "o2" / name).read_bytes()


def test_saved_corrections_are_honoured(pair, tmp_path):
    out = tmp_path / "out"
    assert run("match", *pair, "-o", out, "-q") == 0
    doc = json.loads((out / "correspondence.json").read_text())
    first = doc["region_matches"][0]
    other_b = [m["b"] for m in doc["region_matches"] if m["b"] != first["b"]][0]
    doc["corrections"]["forced"] = [[first["a"], other_b]]
    (out / "correspondence.json").write_text(json.dumps(doc))
    assert run("match", *pair, "-o", out, "-q") == 0
    doc2 = json.loads((out / "correspondence.json").read_text())
    forced = [m for m in doc2["region_matches"] if m["source"] == "user"]
    assert [(m["a"], m["b"]) for m in forced] == [(first["a"], other_b)]
    assert doc2["corrections"]["forced"] == [[first["a"], other_b]]


@pytest.mark.parametrize("method", ["s", "sc", "scd"])
@pytest.mark.parametrize("preset", ["paper", "default"])
def test_methods_and_presets(tmp_path, method, preset):
    a, b = tmp_path / "a.png", tmp_path / "b.png"
    write_png(a, figure(thickness=4))
    write_png(b, figure(4, 4, thickness=4))
    assert run("match", a, b, "-o", tmp_path / "o", "--method", method, "--preset", preset, "-q") == 0


def _bad_inputs(tmp_path):
    missing = tmp_path / "missing.png"
    text = tmp_path / "text.png"
    text.write_text("not an image")
    white = tmp_path / "white.png"
    write_png(white, np.full((50, 50, 3), 255, np.uint8))
    black = tmp_path / "black.png"
    write_png(black, np.zeros((50, 50, 3), np.uint8))
    empty = tmp_path / "empty.png"
    empty.write_bytes(b"")
    return {"missing": (missing, "no such file"), "text": (text, "not a readable image"),
            "white": (white, "no line pixels"), "black": (black, "no closed areas"),
            "empty": (empty, "not a readable image")}


@pytest.mark.parametrize("case", ["missing", "text", "white", "black", "empty"])
def test_bad_input_one_line_exit_2_nothing_written(tmp_path, pair, capsys, case):
    bad, message = _bad_inputs(tmp_path)[case]
    out = tmp_path / "out"
    assert run("match", pair[0], bad, "-o", out, "-q") == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(bad) in err[0] and message in err[0]
    assert "Traceback" not in err[0]
    assert not out.exists()


def test_too_large_is_refused(tmp_path, pair, capsys, monkeypatch):
    import nakawari.io._images as images

    monkeypatch.setattr(images, "MAX_PIXELS", 1000)
    assert run("match", *pair, "-o", tmp_path / "o", "-q") == 2
    assert "above the limit of 1000" in capsys.readouterr().err


def test_allowed_variants_are_handled(tmp_path):
    base = figure()
    grey = base[:, :, 0]
    variants = {}
    variants["rgba.png"] = np.dstack([np.zeros_like(grey)] * 3 + [255 - grey])  # lines in alpha
    Image.fromarray(variants["rgba.png"], "RGBA").save(tmp_path / "rgba.png")
    Image.fromarray((grey.astype(np.uint16) * 257)).save(tmp_path / "16bit.png")
    Image.fromarray(grey).convert("P").save(tmp_path / "palette.png")
    write_png(tmp_path / "bigger.png", figure(h=200, w=260))
    ref = tmp_path / "ref.png"
    write_png(ref, base)
    for name in ("rgba.png", "16bit.png", "palette.png", "bigger.png"):
        out = tmp_path / ("o_" + name)
        assert run("match", ref, tmp_path / name, "-o", out, "-q") == 0, name
        doc = json.loads((out / "correspondence.json").read_text())
        assert len(doc["regions"]["b"]) == 6, name
        assert len(doc["region_matches"]) == 6, name
    assert (read_image(tmp_path / "rgba.png") == base).all()


@pytest.mark.parametrize("bad", [[[1, "x"]], [[1]], "nope", [[True, 2]]])
def test_malformed_saved_corrections_are_one_line_errors(pair, tmp_path, capsys, bad):
    out = tmp_path / "out"
    assert run("match", *pair, "-o", out, "-q") == 0
    doc = json.loads((out / "correspondence.json").read_text())
    doc["corrections"]["forced"] = bad
    (out / "correspondence.json").write_text(json.dumps(doc))
    before = (out / "correspondence.json").read_bytes()
    assert run("match", *pair, "-o", out, "-q") == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "corrections.forced: expected a list of [a, b] pairs" in err[0]
    assert (out / "correspondence.json").read_bytes() == before
