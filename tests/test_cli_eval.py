"""``nakawari eval`` and ``nakawari synth``: tables, JSON, and one-line errors on bad input."""

import json

import numpy as np
import pytest

from nakawari.cli import main
from nakawari.io import write_png
from nakawari.io._synth import read_case
from nakawari.synth import generate_case

SMALL = "180x240"


def run(*args):
    return main([str(x) for x in args])


def palette(parts):
    """RGB ground truth of a part-id map: a distinct colour per part, black lines."""
    rng = np.random.default_rng(0)
    colours = rng.integers(1, 255, size=(int(parts.max()) + 1, 3)).astype(np.uint8)
    colours[0] = 0
    return colours[parts]


@pytest.fixture
def dataset(tmp_path):
    """A folder in the layout of ../shared/data/real/*: line/ and gt/, 3 frames."""
    root = tmp_path / "toy"
    (root / "line").mkdir(parents=True)
    (root / "gt").mkdir()
    case = generate_case("ca", seed=2, size=(180, 240))
    for name, image, parts in (("0001", case.a, case.parts_a), ("0002", case.b, case.parts_b), ("0003", case.a, case.parts_a)):
        write_png(root / "line" / f"{name}.png", image)
        write_png(root / "gt" / f"{name}.png", palette(parts))
    return root


def test_eval_synthetic_prints_the_tables_and_writes_json(tmp_path, capsys):
    out = tmp_path / "r.json"
    assert run("eval", "--methods", "s,overlap", "--synthetic", "ca,cb", "--count", 1, "--size", SMALL, "--json", out, "-q") == 0
    text = capsys.readouterr().out
    for title in ("Colour-transfer", "AreaMatch [%]", "Corrections to complete", "LineMatch [%]"):
        assert title in text
    assert "| method  |" in text and "| overlap |" in text
    doc = json.loads(out.read_text())
    assert doc["meta"]["synthetic"]["kinds"] == ["ca", "cb"]
    assert [(p["dataset"], p["method"]) for p in doc["pairs"]] == [("ca", "s"), ("ca", "overlap"), ("cb", "s"), ("cb", "overlap")]
    assert all(p["complete"] and 0 <= p["area"]["accuracy"] <= 1 for p in doc["pairs"])
    assert set(doc["summary"]) == {"s", "overlap"}


def test_eval_real_layout_folder_and_determinism(dataset, tmp_path, capsys):
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    assert run("eval", "--methods", "sc,overlap", "--data", dataset, "--json", a, "-q") == 0
    text = capsys.readouterr().out
    assert "| method  |  toy |" in text
    assert "AreaMatch" not in text  # real data: colour transfer only
    doc = json.loads(a.read_text())
    assert [p["pair"] for p in doc["pairs"]] == ["0001-0002", "0001-0002", "0002-0003", "0002-0003"]
    assert all(p["area"] is None and p["corrections"] is None for p in doc["pairs"])
    assert len(doc["frames"]) == 3 and all(f["purity"] > 0.99 for f in doc["frames"])
    assert run("eval", "--methods", "sc,overlap", "--data", dataset, "--json", b, "-q") == 0
    assert a.read_bytes() == b.read_bytes()


def test_eval_default_methods_include_every_registered_matcher(dataset, tmp_path):
    from nakawari.match import METHODS

    out = tmp_path / "r.json"
    assert run("eval", "--data", dataset, "--json", out, "-q") == 0
    assert json.loads(out.read_text())["meta"]["methods"] == [*METHODS, "overlap"]


def one_line_error(capsys, *args, must_not_exist=None):
    assert run(*args) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("nakawari: error: "), err
    if must_not_exist is not None:
        assert not must_not_exist.exists()
    return err[0]


def test_eval_bad_input_is_one_line_and_writes_nothing(dataset, tmp_path, capsys):
    out = tmp_path / "r.json"
    assert "no such folder" in one_line_error(capsys, "eval", "--data", tmp_path / "nope", "--json", out, must_not_exist=out)
    (tmp_path / "half" / "line").mkdir(parents=True)
    msg = one_line_error(capsys, "eval", "--data", tmp_path / "half", "--json", out, must_not_exist=out)
    assert "gt/ is missing" in msg
    msg = one_line_error(capsys, "eval", "--methods", "s,magic", "--data", dataset, "--json", out, must_not_exist=out)
    assert "--methods: unknown name 'magic'" in msg
    assert "--synthetic" in one_line_error(capsys, "eval", "--synthetic", "ce", "--json", out, must_not_exist=out)
    assert "nothing to evaluate" in one_line_error(capsys, "eval", "--methods", "s")
    assert "does not exist" in one_line_error(capsys, "eval", "--data", dataset, "--json", tmp_path / "no" / "r.json")
    (dataset / "gt" / "0002.png").unlink()
    msg = one_line_error(capsys, "eval", "--data", dataset, "--json", out, must_not_exist=out)
    assert "no ground truth for 0002.png" in msg


def test_eval_unreadable_frame_is_one_line(dataset, tmp_path, capsys):
    (dataset / "line" / "0002.png").write_bytes(b"not a png")
    out = tmp_path / "r.json"
    assert "0002.png" in one_line_error(capsys, "eval", "--data", dataset, "--json", out, "-q", must_not_exist=out)


def test_synth_writes_a_case_that_reads_back(tmp_path):
    out = tmp_path / "case"
    assert run("synth", out, "--kind", "cb", "--seed", 3, "--size", SMALL, "--degrade", "shade,gaps", "-q") == 0
    back = read_case(out)
    ref = generate_case("cb", seed=3, size=(180, 240), degradations=("shade", "gaps"))
    assert back.kind == "cb" and back.seed == 3 and back.degradations == ("shade", "gaps")
    assert np.array_equal(back.a, ref.a) and np.array_equal(back.parts_b, ref.parts_b)


def test_synth_bad_input(tmp_path, capsys):
    out = tmp_path / "case"
    assert "--degrade: unknown name 'fog'" in one_line_error(capsys, "synth", out, "--degrade", "fog", must_not_exist=out)
    assert "--size" in one_line_error(capsys, "synth", out, "--size", "big", must_not_exist=out)
    assert "size" in one_line_error(capsys, "synth", out, "--size", "10x10", must_not_exist=out)
    (tmp_path / "file").write_text("x")
    assert "not a folder" in one_line_error(capsys, "synth", tmp_path / "file")
