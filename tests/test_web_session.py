"""The correction UI's session logic: edits, undo/redo, restore, validation, no HTTP."""

import threading

import numpy as np
import pytest

from nakawari.match import Constraints
from nakawari.pipeline import analyse_frame, correspond, pair_of
from nakawari.synth import generate_case
from nakawari.web import LOW_CONFIDENCE, Conflict, Session

FRAMES = {"a": {"path": "/k/a.png", "sha256": "aa"}, "b": {"path": "/k/b.png", "sha256": "bb"}}


@pytest.fixture(scope="module")
def frames():
    case = generate_case("ca", seed=1, size=(240, 320))
    return analyse_frame(case.a), analyse_frame(case.b)


def make(frames, **kw):
    kw.setdefault("method", "scd")
    return Session(*frames, frames=FRAMES, preset="default", **kw)


def a2b(state):
    return {p["a"]: p["b"] for p in state["pairs"]}


def two_pairs(state):
    """Two automatic pairs (a0, b0), (a1, b1) of non-background areas."""
    ps = [p for p in state["pairs"] if p["a"] > 1 and p["b"] > 1 and not p["user"]]
    return (ps[0]["a"], ps[0]["b"]), (ps[1]["a"], ps[1]["b"])


def test_opening_solves_once_with_the_precomputed_features(frames):
    s = make(frames)
    fa, fb = frames
    want = correspond(fa, fb, method="scd", features=pair_of(fa, fb)).matching
    st = s.state()
    assert st["version"] == 0 and st["n_corrections"] == 0 and st["history"]["undo"] is None
    assert [[p["a"], p["b"]] for p in st["pairs"]] == want.pairs.tolist()
    assert s.features.matches.shape == (fa.labeling.n, fb.labeling.n)


def test_pair_forces_the_pair_and_forbids_the_old_ones(frames):
    s = make(frames)
    (a0, b0), (a1, b1) = two_pairs(s.state())
    st = s.pair(a0, b1)
    assert st["version"] == 1
    assert a2b(st)[a0] == b1
    assert st["corrections"]["forced"] == [[a0, b1]]
    assert sorted(map(tuple, st["corrections"]["forbidden"])) == sorted([(a0, b0), (a1, b1)])
    assert st["n_corrections"] == 1  # the forbidden pairs are implied by the forced one
    assert st["history"]["undo"] == f"pair A {a0} with B {b1}"
    user = [p for p in st["pairs"] if p["user"]]
    assert [(p["a"], p["b"], p["confidence"], p["low"]) for p in user] == [(a0, b1, 1.0, False)]


def test_re_pairing_after_a_mistaken_click_frees_the_pairs_it_forbade(frames):
    s = make(frames)
    auto = a2b(s.state())
    (a0, b0), (a1, b1) = two_pairs(s.state())
    s.pair(a0, b1)  # a mistake: b1 belongs to a1
    assert [a1, b1] in s.state()["corrections"]["forbidden"]
    st = s.pair(a0, b0)  # the fix
    assert st["corrections"]["forced"] == [[a0, b0]]
    assert [a1, b1] not in st["corrections"]["forbidden"]
    assert st["n_corrections"] == 1 and a2b(st) == {**auto, a0: b0}
    s.pair(a0, b1)
    st = s.no_match("a", a0)  # "no match" drops the forced pair and what it forbade too
    assert st["corrections"]["forced"] == [] and [a1, b1] not in st["corrections"]["forbidden"]
    assert a2b(st)[a1] == b1


def test_undo_redo_and_a_new_edit_dropping_the_redo(frames):
    s = make(frames)
    auto = s.state()
    (a0, _), (_, b1) = two_pairs(auto)
    s.pair(a0, b1)
    st = s.undo()
    assert st["pairs"] == auto["pairs"] and st["version"] == 2 and st["history"]["redo"] == f"pair A {a0} with B {b1}"
    st = s.redo()
    assert a2b(st)[a0] == b1 and st["history"]["redo"] is None
    s.undo()
    st = s.no_match("b", b1)
    assert st["history"]["length"] == 1 and st["history"]["redo"] is None
    assert b1 in st["unmatched"]["b"] and b1 not in a2b(st).values()
    with pytest.raises(Conflict, match="nothing to redo"):
        s.redo()
    s.undo()
    with pytest.raises(Conflict, match="nothing to undo"):
        s.undo()


def test_no_match_unpair_clear_and_reset(frames):
    s = make(frames)
    (a0, b0), (a1, b1) = two_pairs(s.state())
    st = s.no_match("a", a0)
    assert a0 in st["unmatched"]["a"] and st["corrections"]["unmatched_a"] == [a0]
    st = s.pair(a0, b0)  # pairing clears the "no match" mark
    assert st["corrections"]["unmatched_a"] == [] and a2b(st)[a0] == b0
    st = s.unpair(a1, b1)
    assert a2b(st).get(a1) != b1 and [a1, b1] in st["corrections"]["forbidden"]
    with pytest.raises(ValueError, match=f"A {a1} and B {b1} are not a matched pair"):
        s.unpair(a1, b1)
    st = s.clear("a", a0)
    assert all(a0 not in (p[0],) for p in st["corrections"]["forced"] + st["corrections"]["forbidden"])
    assert st["corrections"]["forbidden"] == [[a1, b1]]
    st = s.reset()
    assert st["n_corrections"] == 0 and st["history"]["undo"] == "reset to automatic"
    st = s.undo()
    assert st["corrections"]["forbidden"] == [[a1, b1]]


def test_repeating_an_edit_is_a_no_op_that_keeps_the_version(frames):
    s = make(frames)
    (a0, _), (_, b1) = two_pairs(s.state())
    v = s.pair(a0, b1)["version"]
    assert s.pair(a0, b1)["version"] == v
    assert s.no_match("a", a0)["version"] == v + 1
    assert s.no_match("a", a0)["version"] == v + 1
    assert s.state()["history"]["length"] == 2
    assert s.reset()["version"] == v + 2
    assert s.reset()["version"] == v + 2


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda s: s.pair(0, 1), r"a: expected an area id of A in 1\.\.\d+, got 0"),
        (lambda s: s.pair(1, 10_000), r"b: expected an area id of B in 1\.\.\d+, got 10000"),
        (lambda s: s.pair(True, 1), "a: expected an area id of A"),
        (lambda s: s.pair("3", 1), "a: expected an area id of A"),
        (lambda s: s.no_match("c", 1), "side: expected 'a' or 'b', got 'c'"),
        (lambda s: s.clear("a", -1), "id: expected an area id of A"),
        (lambda s: s.set_method("nope"), "method: expected one of"),
        (lambda s: s.set_view({"count": -1}), r"view.count: expected an int in 1\.\.48, got -1"),
        (lambda s: s.set_view({"zoom": 2}), "view: expected keys"),
    ],
)
def test_bad_arguments_raise_value_errors_naming_them(frames, call, message):
    s = make(frames)
    with pytest.raises(ValueError, match=message):
        call(s)
    assert s.version == 0


def test_a_stale_version_is_a_conflict(frames):
    s = make(frames)
    (a0, _), (_, b1) = two_pairs(s.state())
    s.pair(a0, b1, expected=0)
    with pytest.raises(Conflict, match="the project changed"):
        s.no_match("a", a0, expected=0)
    assert s.version == 1


def test_a_failed_save_leaves_the_state_unchanged(frames):
    calls = []

    def save(session):
        calls.append(session.version)
        if len(calls) > 1:
            raise OSError("disk full")

    s = make(frames, save=save)
    (a0, _), (_, b1) = two_pairs(s.state())
    s.pair(a0, b1)
    before = s.state()
    with pytest.raises(OSError, match="disk full"):
        s.no_match("b", b1)
    assert s.state() == before
    with pytest.raises(OSError):
        s.undo()
    assert s.state() == before and calls == [1, 2, 2]


def test_the_saved_ui_state_restores_history_position_and_version(frames):
    s = make(frames)
    (a0, b0), (a1, b1) = two_pairs(s.state())
    s.pair(a0, b1)
    s.no_match("a", a1)
    s.set_view({"mode": "strokes", "count": 5})
    s.undo()
    ui = s.ui_state()
    back = make(frames, corrections=s.state()["corrections"], saved_frames=FRAMES, saved_state=ui, saved_preset="default")
    assert back.state() == s.state()
    assert back.ui_state() == ui
    assert back.redo()["corrections"]["unmatched_a"] == [a1]


def test_corrections_win_over_an_out_of_date_ui_state(frames):
    s = make(frames)
    (a0, _), (_, b1) = two_pairs(s.state())
    ui = s.ui_state()  # empty history
    other = {"forced": [[a0, b1]], "forbidden": [], "unmatched_a": [], "unmatched_b": []}
    back = make(frames, corrections=other, saved_frames=FRAMES, saved_state=ui)
    assert back.state()["corrections"] == other
    assert back.state()["history"]["length"] == 0
    assert "ui_state.json does not match" in back.warnings[0]


def test_a_changed_keyframe_keeps_the_corrections_in_range(frames):
    n_a = frames[0].labeling.n
    saved = {"forced": [[2, 3], [n_a + 5, 1]], "forbidden": [[2, 4]], "unmatched_a": [], "unmatched_b": [999]}
    changed = {"a": {"path": "/k/a.png", "sha256": "old"}, "b": FRAMES["b"]}
    s = make(frames, corrections=saved, saved_frames=changed, saved_state=make(frames).ui_state())
    st = s.state()
    assert st["corrections"] == {"forced": [[2, 3]], "forbidden": [[2, 4]], "unmatched_a": [], "unmatched_b": []}
    assert len(st["warnings"]) == 1
    assert "keyframe A (/k/a.png) changed" in st["warnings"][0] and "kept 2 of 4" in st["warnings"][0]
    assert st["history"]["length"] == 0


def test_confidence_is_the_score_relative_to_the_median_automatic_score(frames):
    s = make(frames)
    (a0, _), (_, b1) = two_pairs(s.state())
    st = s.pair(a0, b1)
    auto = [p for p in st["pairs"] if not p["user"]]
    median = float(np.median([p["score"] for p in auto]))
    for p in auto:
        assert p["confidence"] == pytest.approx(min(1.0, p["score"] / median), abs=2e-3)
        assert p["low"] == (p["confidence"] < LOW_CONFIDENCE)
    assert any(p["confidence"] == 1.0 for p in auto)


def test_meta_describes_frames_regions_strokes_and_palettes(frames):
    fa, fb = frames
    m = make(frames).meta()
    assert m["frames"]["a"]["n_areas"] == fa.labeling.n and m["frames"]["b"]["width"] == 320
    assert len(m["regions"]["b"]) == fb.labeling.n and m["regions"]["a"][0]["id"] == 1
    assert len(m["strokes"]["a"]) == len(fa.strokes)
    assert len(m["palette"]["areas"]) == fa.labeling.n and m["palette"]["areas"][0].startswith("#")


def test_concurrent_edits_are_serialised(frames):
    saves = []
    s = make(frames, save=lambda sess: saves.append((sess.version, sess.position)))
    ids = [p["a"] for p in s.state()["pairs"]][:8]
    errors = []

    def work(a):
        try:
            s.no_match("a", a)
        except Exception as err:  # pragma: no cover - reported below
            errors.append(err)

    threads = [threading.Thread(target=work, args=(a,)) for a in ids]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == []
    st = s.state()
    assert st["version"] == len(ids) and st["history"]["length"] == len(ids)
    assert sorted(st["corrections"]["unmatched_a"]) == sorted(ids)
    assert saves == [(k, k) for k in range(1, len(ids) + 1)]


def test_constraints_reach_the_matcher(frames):
    s = make(frames)
    (a0, _), (_, b1) = two_pairs(s.state())
    s.pair(a0, b1)
    c = s.constraints
    assert isinstance(c, Constraints) and c.forced == ((a0, b1),)
    assert s.result.constraints == c


def test_the_preview_has_both_keys_around_the_inbetweens(frames):
    s = make(frames)
    fa, fb = frames
    p = s.preview(count=2)
    assert p["times"] == [0.0, pytest.approx(1 / 3), pytest.approx(2 / 3), 1.0]
    assert len(p["images"]) == 4 and p["images"][0] is fa.image and p["images"][-1] is fb.image
    assert all(im.shape == fa.image.shape and im.dtype == np.uint8 for im in p["images"])
    assert s.preview(spacing="0,0.1,0.5,1")["times"] == [0.0, 0.1, 0.5, 1.0]
    assert s.preview(count=1, ease="in")["times"] == [0.0, 0.25, 1.0]
    solve = p["solve"]
    (a0, _), (_, b1) = two_pairs(s.state())
    s.pair(a0, b1)
    assert s.preview(count=2)["solve"] != solve
    s.set_view({"count": 7})
    assert s.state()["solve"] == s.preview(count=2)["solve"]  # the view is not part of the solve


@pytest.mark.parametrize(
    "opts, message",
    [
        ({"count": 0}, r"count: expected an int in 1\.\.48, got 0"),
        ({"count": 49}, r"count: expected an int in 1\.\.48, got 49"),
        ({"spacing": "0,x,1"}, "spacing: expected comma-separated numbers"),
        ({"spacing": "0,0.7,0.3,1"}, "spacing: expected strictly increasing"),
        ({"spacing": "0,0.5,1", "ease": "in"}, "ease: expected 'none' with a spacing list"),
        ({"ease": "bounce"}, "ease: expected one of"),
        ({"interp": "cubic"}, "interp: expected one of"),
        ({"unmatched": "blink"}, "unmatched: expected one of"),
    ],
)
def test_bad_preview_options_are_value_errors(frames, opts, message):
    with pytest.raises(ValueError, match=message):
        make(frames).preview(**opts)


def test_another_preset_is_reported_like_a_changed_keyframe(frames):
    s = make(frames, corrections={"forced": [[2, 3]]}, saved_frames=FRAMES, saved_preset="paper")
    assert "the labeling preset changed from 'paper' to 'default'" in s.warnings[0]
    assert s.state()["corrections"]["forced"] == [[2, 3]]
