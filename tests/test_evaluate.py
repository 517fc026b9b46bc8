"""Evaluation metrics pinned on tiny hand-made cases with known answers."""

import json

import numpy as np
import pytest

from drawings import figure
from nakawari import evaluate as ev
from nakawari.label import label_areas
from nakawari.match import Constraints, Matching
from nakawari.match._types import one_to_one
from nakawari.pipeline import analyse_frame, pair_of
from nakawari.strokes import Stroke, StrokeMatching


def matching(pairs, n_a, n_b, scores=None):
    pairs = np.array(pairs, dtype=np.int64).reshape(-1, 2)
    scores = np.ones(len(pairs)) if scores is None else np.asarray(scores, float)
    return Matching(pairs, scores, np.zeros(len(pairs), bool), n_a, n_b, "test")


# Four areas in a row, each 4x4 px, separated by one-pixel line columns:
# ids 1..4 from left to right; gt colours per area given per test.
def strip(ids=(1, 2, 3, 4), width=4, height=4):
    row = []
    for k, i in enumerate(ids):
        if k:
            row.append(0)
        row += [i] * width
    return np.array([row] * height, dtype=np.int32)


# ---------------------------------------------------------------------- gt codes / segments


def test_gt_codes_rgb_black_is_line_and_int_maps_pass_through():
    rgb = np.array([[[0, 0, 0], [255, 0, 0], [0, 0, 1]]], np.uint8)
    assert ev.gt_codes(rgb).tolist() == [[0, 255 << 16, 1]]
    assert ev.gt_codes(np.array([[0, 7]], np.int32)).tolist() == [[0, 7]]


@pytest.mark.parametrize("bad", [np.zeros((2, 2, 4), np.uint8), np.zeros((2, 2), float), np.array([[-1]])])
def test_gt_codes_rejects_other_shapes(bad):
    with pytest.raises(ValueError, match="gt"):
        ev.gt_codes(bad)


def test_gt_segments_split_one_colour_by_lines_and_drop_small():
    gt = strip((5, 5, 5, 9))
    gt[0, 0] = 0  # first segment now 15 px
    seg = ev.gt_segments(gt, min_size=16)
    assert seg.max() == 3  # the 15 px segment is dropped
    assert (seg[:, :4] == 0).all() and (seg == 0).sum() == 16 + 3 * 4
    assert set(np.unique(seg[:, 5:9])) == {1}
    assert ev.gt_segments(gt, min_size=1).max() == 4


def test_gt_segments_are_four_connected():
    gt = np.array([[3, 0], [0, 3]])
    assert ev.gt_segments(gt, min_size=1).max() == 2
    with pytest.raises(ValueError, match="min_size"):
        ev.gt_segments(gt, min_size=0)


# ---------------------------------------------------------------------- purity


def test_purity_perfect_merged_and_unlabelled():
    gt = strip((1, 2, 3, 4))
    assert ev.labeling_purity(strip(), gt) == 1.0
    merged = strip((1, 1, 3, 4))  # one area over two gt colours: half of it is impure
    assert ev.labeling_purity(merged, gt) == pytest.approx(48 / 64)
    hole = strip()
    hole[0, :4] = 0  # 4 px without an area count as impure
    assert ev.labeling_purity(hole, gt) == pytest.approx(60 / 64)
    # over-segmentation costs nothing; line pixels of the gt never count
    assert ev.labeling_purity(np.arange(gt.size).reshape(gt.shape) + 1, gt) == 1.0


def test_purity_on_rgb_and_shape_errors():
    rgb = np.zeros((4, 9, 3), np.uint8)
    rgb[:, :4] = (255, 0, 0)
    rgb[:, 5:] = (255, 0, 0)  # same colour on both sides
    lab = strip((1, 2), width=4)
    assert ev.labeling_purity(lab, rgb) == 1.0
    assert ev.labeling_purity(np.ones_like(lab), rgb) == 1.0
    with pytest.raises(ValueError, match="filled_labels: expected shape"):
        ev.labeling_purity(lab[:, :5], rgb)
    with pytest.raises(ValueError, match="gt_rgb: expected at least one non-line"):
        ev.labeling_purity(lab, np.zeros_like(rgb))


# ---------------------------------------------------------------------- colour transfer


def test_colour_transfer_perfect_and_swapped():
    lab = strip()
    gt = strip((10, 20, 30, 40))
    perfect = matching([(1, 1), (2, 2), (3, 3), (4, 4)], 4, 4)
    r = ev.colour_transfer_accuracy(lab, gt, lab, gt, perfect)
    assert (r.a_to_b, r.b_to_a, r.mean) == (1.0, 1.0, 1.0)
    assert (r.segments_a, r.segments_b, r.correct_a_to_b, r.correct_b_to_a) == (4, 4, 4, 4)
    swapped = matching([(1, 2), (2, 1), (3, 3), (4, 4)], 4, 4)
    r = ev.colour_transfer_accuracy(lab, gt, lab, gt, swapped)
    assert (r.a_to_b, r.b_to_a, r.mean) == (0.5, 0.5, 0.5)


def test_colour_transfer_semantic_colours_forgive_swaps_of_same_colour():
    lab = strip()
    gt = strip((10, 10, 30, 40))  # two "gloves" of one colour
    swapped = matching([(1, 2), (2, 1), (3, 3), (4, 4)], 4, 4)
    assert ev.colour_transfer_accuracy(lab, gt, lab, gt, swapped).mean == 1.0


def test_colour_transfer_unmatched_area_carries_no_colour():
    lab = strip()
    gt = strip((10, 20, 30, 40))
    m = matching([(1, 1), (2, 2), (3, 3)], 4, 4)  # area 4 of both frames unmatched
    r = ev.colour_transfer_accuracy(lab, gt, lab, gt, m)
    assert (r.a_to_b, r.b_to_a) == (0.75, 0.75)


def test_colour_transfer_directions_differ_and_leaking_area_is_right_once():
    gt = strip((10, 20, 30, 40))
    la = strip((1, 1, 2, 3))  # area 1 of A leaks over two gt segments
    lb = strip()
    m = matching([(1, 1), (2, 3), (3, 4)], 3, 4)
    r = ev.colour_transfer_accuracy(la, gt, lb, gt, m)
    # A->B: area 1 of A is colour 10 (tie 10/20 -> smaller), carried to B1 (right);
    # B2 has no partner (wrong); B3, B4 right -> 3/4.
    assert r.a_to_b == 0.75 and r.correct_a_to_b == 3
    # B->A: colour 10 from B1 covers both segments 10 and 20 of A -> only one right.
    assert r.b_to_a == 0.75 and r.segments_a == 4


def test_colour_transfer_ignores_predicted_line_pixels():
    gt = strip((10, 20, 30, 40))
    lab = strip()
    lab[:3, :4] = 0  # most of area 1 predicted as line: the rest still decides
    m = matching([(1, 1), (2, 2), (3, 3), (4, 4)], 4, 4)
    assert ev.colour_transfer_accuracy(lab, gt, lab, gt, m).mean == 1.0
    lab[:, :4] = 0  # a segment with no predicted pixel at all is wrong
    m = matching([(2, 2), (3, 3), (4, 4)], 4, 4)
    assert ev.colour_transfer_accuracy(lab, gt, lab, gt, m).mean == 0.75


def test_colour_transfer_validates():
    lab, gt = strip(), strip((10, 20, 30, 40))
    with pytest.raises(ValueError, match="labels_b: expected shape"):
        ev.colour_transfer_accuracy(lab, gt, lab[:, :5], gt, matching([], 4, 4))
    with pytest.raises(ValueError, match="matching: expected n_a >= 4"):
        ev.colour_transfer_accuracy(lab, gt, lab, gt, matching([], 3, 4))


# ---------------------------------------------------------------------- AreaMatch


def test_area_truth_is_majority_part_and_zero_for_spurious_areas():
    lab = np.array([[1, 1, 1, 2, 3]])
    parts = np.array([[4, 4, 5, 0, 6]])
    t = ev.area_truth(lab, parts, lab, parts)
    assert t.a.tolist() == [0, 4, 0, 6]


def test_area_match_perfect_and_swap_costs_four_of_eight():
    t = ev.AreaTruth(np.array([0, 1, 2, 3, 4]), np.array([0, 1, 2, 3, 4]))
    perfect = matching([(1, 1), (2, 2), (3, 3), (4, 4)], 4, 4)
    assert ev.area_match(perfect, t) == ev.AreaMatchScore(1.0, 0, 4, 4)
    swap = matching([(1, 2), (2, 1), (3, 3), (4, 4)], 4, 4)
    assert ev.area_match(swap, t) == ev.AreaMatchScore((8 - 4) / 8, 4, 4, 4)


def test_area_match_unmatched_rules():
    # part 5 exists only in A: leaving it unmatched is right; matching it is wrong.
    t = ev.AreaTruth(np.array([0, 1, 5]), np.array([0, 1]))
    assert ev.area_match(matching([(1, 1)], 2, 1), t).accuracy == 1.0
    assert ev.area_match(matching([(2, 1)], 2, 1), t).mismatched == 3
    # part 2 exists in both but is left unmatched on both sides: two mismatches.
    t = ev.AreaTruth(np.array([0, 1, 2]), np.array([0, 1, 2]))
    assert ev.area_match(matching([(1, 1)], 2, 2), t) == ev.AreaMatchScore(0.5, 2, 2, 2)
    # a spurious area (part 0) is right only when unmatched.
    t = ev.AreaTruth(np.array([0, 1, 0]), np.array([0, 1, 0]))
    assert ev.area_match(matching([(1, 1)], 2, 2), t).accuracy == 1.0
    assert ev.area_match(matching([(1, 1), (2, 2)], 2, 2), t).mismatched == 2


def test_area_match_split_part_surplus_area_may_stay_unmatched():
    # part 3 is split into two areas in A (an occluder) and is one area in B.
    t = ev.AreaTruth(np.array([0, 1, 3, 3]), np.array([0, 1, 3]))
    assert ev.area_match(matching([(1, 1), (2, 2)], 3, 2), t).accuracy == 1.0
    assert ev.area_match(matching([(1, 1), (2, 2), (3, 2)], 3, 2, [1, 2, 1]), t).accuracy == 1.0
    # ...but not while B's area of part 3 is matched wrongly.
    assert ev.area_match(matching([(1, 2), (2, 1)], 3, 2), t).mismatched == 5


def test_area_match_validates_truth_length():
    with pytest.raises(ValueError, match="truth: expected 3 and 3 entries"):
        ev.area_match(matching([], 2, 2), ev.AreaTruth(np.zeros(2, int), np.zeros(3, int)))


# ---------------------------------------------------------------------- LineMatch


def stroke(i, regions):
    return Stroke(id=i, regions=regions, points=np.zeros((2, 2)), widths=np.ones(2))


def test_line_match_identity_is_the_pair_of_true_parts():
    t = ev.AreaTruth(np.array([0, 1, 2, 3]), np.array([0, 1, 2, 3]))
    sa = (stroke(1, (1, 2)), stroke(2, (1, 3)), stroke(3, (2, 3)), stroke(4, (2, 2)))  # 4 is open
    sb = (stroke(1, (1, 2)), stroke(2, (1, 3)), stroke(3, (2, 3)))
    perfect = StrokeMatching(np.array([[1, 1], [2, 2], [3, 3]]), np.ones(3))
    assert ev.line_match(perfect, sa, sb, t) == ev.LineMatchScore(1.0, 0, 3, 3)
    swapped = StrokeMatching(np.array([[1, 2], [2, 1], [3, 3]]), np.ones(3))
    assert ev.line_match(swapped, sa, sb, t) == ev.LineMatchScore(2 / 6, 4, 3, 3)
    unmatched = StrokeMatching(np.array([[1, 1], [2, 2]]), np.ones(2))
    assert ev.line_match(unmatched, sa, sb, t) == ev.LineMatchScore(4 / 6, 2, 3, 3)


def test_line_match_uses_parts_not_area_ids():
    # B numbers its areas differently: the stroke between parts 1 and 2 is (2, 3) there.
    ta, tb = np.array([0, 1, 2, 3]), np.array([0, 3, 1, 2])
    sa = (stroke(1, (1, 2)),)
    sb = (stroke(1, (2, 3)),)
    m = StrokeMatching(np.array([[1, 1]]), np.ones(1))
    assert ev.line_match(m, sa, sb, ev.AreaTruth(ta, tb)).accuracy == 1.0


# ---------------------------------------------------------------------- overlap baseline


def test_overlap_baseline_identity_shift_and_constraints():
    lab = label_areas(figure())
    m = ev.overlap_match(lab, lab)
    assert m.method == "overlap" and m.pairs.tolist() == [[k, k] for k in range(1, lab.n + 1)]
    c = Constraints(forced=((1, 2),), unmatched_a=(3,))
    m = ev.overlap_match(lab, lab, constraints=c)
    assert [1, 2] in m.pairs.tolist() and 3 not in m.pairs[:, 0]
    other = label_areas(figure(0, 0, h=150, w=190))  # different size: common part compared
    assert len(ev.overlap_match(lab, other).pairs) == lab.n


# ---------------------------------------------------------------------- corrections


def grid_labeling():
    """Four closed areas of different sizes and the background: 5 areas."""
    im = np.full((60, 100, 3), 255, np.uint8)
    im[10, 5:95] = im[50, 5:95] = 0
    im[10:51, 5] = im[10:51, 94] = 0
    im[10:51, 50] = im[10:51, 70] = im[10:51, 85] = 0
    return label_areas(im)


def fixed_solver(proposals, n_a, n_b):
    return lambda c: one_to_one(list(proposals), n_a, n_b, c, "fixed")


def test_corrections_one_correction_fixes_a_swap_when_the_matcher_resolves():
    lab = grid_labeling()
    n = lab.n
    t = ev.AreaTruth(np.arange(n + 1), np.arange(n + 1))
    big = int(np.argsort(-lab.areas)[1]) + 1  # the largest closed area after the background
    small = int(np.argsort(-lab.areas)[2]) + 1
    props = [(1.0, k, k) for k in range(1, n + 1)] + [(2.0, big, small), (2.0, small, big)]
    run = ev.corrections_to_complete(fixed_solver(props, n, n), lab, lab, t)
    assert run.complete and run.count == 1
    assert run.constraints.forced == ((big, big),)
    assert run.accuracy == ((2 * n - 4) / (2 * n), 1.0)


def test_corrections_zero_when_right_and_no_match_for_partless_areas():
    lab = grid_labeling()
    n = lab.n
    t = ev.AreaTruth(np.arange(n + 1), np.arange(n + 1))
    run = ev.corrections_to_complete(fixed_solver([(1.0, k, k) for k in range(1, n + 1)], n, n), lab, lab, t)
    assert (run.count, run.complete, run.accuracy) == (0, True, (1.0,))
    # area 2 of A has no counterpart in B (its part is absent there) but is matched.
    tb = np.arange(n + 1)
    tb[2] = 99
    props = [(1.0, k, k) for k in range(1, n + 1)]
    run = ev.corrections_to_complete(fixed_solver(props, n, n), lab, lab, ev.AreaTruth(np.arange(n + 1), tb))
    # one "no match" on A's area fixes both sides: B's area 2 (part 99) is then right unmatched
    assert run.complete and run.count == 1
    assert run.constraints.unmatched_a == (2,) and run.constraints.unmatched_b == ()


def test_corrections_surplus_piece_gets_no_match_instead_of_stealing_a_right_partner():
    lab = grid_labeling()
    n = lab.n
    ta = np.arange(n + 1)
    ta[4] = 3  # area 4 of A is a second piece of part 3 (an occluder splits it in A)
    tb = np.arange(n + 1)  # area 4 of B is part 4, which A does not show
    props = [(1.0, k, k) for k in range(1, n + 1)]
    run = ev.corrections_to_complete(fixed_solver(props, n, n), lab, lab, ev.AreaTruth(ta, tb))
    # forcing A4 onto B3 would break the right pair (3, 3); "no match" fixes A4 and B4 at once
    assert (run.count, run.complete) == (1, True)
    assert run.constraints.forced == () and run.constraints.unmatched_a == (4,)


def test_corrections_cap_and_a_solver_that_ignores_corrections():
    lab = grid_labeling()
    n = lab.n
    t = ev.AreaTruth(np.arange(n + 1), np.arange(n + 1))
    swap = matching([(1, 2), (2, 1)] + [(k, k) for k in range(3, n + 1)], n, n)
    run = ev.corrections_to_complete(lambda c: swap, lab, lab, t, max_corrections=0)
    assert (run.count, run.complete) == (0, False)
    with pytest.raises(ValueError, match="solve: expected a matching that honours the constraints, got one that breaks forced pair"):
        ev.corrections_to_complete(lambda c: swap, lab, lab, t)


# ---------------------------------------------------------------------- runner on the real pipeline


def test_identical_frames_score_perfectly_with_every_method():
    f = analyse_frame(figure())
    parts = f.labeling.labels  # the labeling itself as exact truth
    pf = pair_of(f, f)
    for method in ev.method_names():
        s = ev.score_pair(f, f, method, features=pf, gt_a=parts, gt_b=parts, parts=(parts, parts))
        assert s.colour.mean == 1.0 and s.area.accuracy == 1.0, method
        assert s.line.accuracy == 1.0 and s.corrections == 0 and s.complete, method


def test_synthetic_case_runs_and_corrections_complete():
    from nakawari.synth import generate_case

    case = generate_case("cb", seed=1, size=(180, 240))
    frames, pairs = ev.evaluate_cases([case], ["sc", "overlap"])
    assert [f.name for f in frames] == ["cb/1 A", "cb/1 B"]
    assert [p.method for p in pairs] == ["sc", "overlap"]
    for p in pairs:
        assert p.complete and 0 <= p.area.accuracy <= 1 and 0 <= p.line.accuracy <= 1
        assert (p.corrections == 0) == (p.area.accuracy == 1.0)
    text = ev.format_tables(frames, pairs)
    for title in ("Colour-transfer", "AreaMatch [%]", "Corrections to complete", "LineMatch [%]", "purity"):
        assert title in text
    doc = ev.results_document(frames, pairs, meta={"x": 1})
    assert json.loads(json.dumps(doc)) == doc
    assert doc["summary"]["sc"]["cb"]["pairs"] == 1


def test_unknown_method_is_rejected():
    with pytest.raises(ValueError, match="methods: expected names from"):
        ev.check_methods(["s", "nope"])


# ---------------------------------------------------------------------- real data (skipped without it)


def test_purity_on_a_real_cel_default_vs_paper_preset(data_dir):
    from nakawari.io import read_image
    from nakawari.label import PRESETS

    line = read_image(data_dir / "real" / "cels" / "line" / "0001.png")
    gt = read_image(data_dir / "real" / "cels" / "gt" / "0001.png")
    good = ev.labeling_purity(label_areas(line, params=PRESETS["default"]).filled, gt)
    paper = ev.labeling_purity(label_areas(line, params=PRESETS["paper"]).filled, gt)
    assert good > 0.99 and paper < 0.7
