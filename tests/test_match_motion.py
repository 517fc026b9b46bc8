"""The default ``motion`` matcher on the situations it must handle, with known answers."""

import cv2
import numpy as np
import pytest

from drawings import blank, figure, probe_ids
from nakawari.match import Constraints, MotionParams, match
from nakawari.pipeline import analyse_frame, correspond, pair_of
from nakawari.synth import generate_case, generate_many_areas


def truth_accuracy(fa, fb, m, parts_a, parts_b):
    """Share of the areas of A (>= 10 px) whose partner has the same majority part."""
    def majority(lab, parts):
        out = {}
        for r in lab.regions:
            vals = parts[lab.labels == r.id]
            vals = vals[vals > 0]
            out[r.id] = int(np.bincount(vals).argmax()) if len(vals) else 0
        return out
    ma, mb = majority(fa.labeling, parts_a), majority(fb.labeling, parts_b)
    a2b = m.a_to_b()
    present_b = set(mb.values())
    ok = total = 0
    for r in fa.labeling.regions:
        if r.area < 10:
            continue
        total += 1
        j = a2b[r.id]
        ok += (mb.get(j) == ma[r.id]) if j else (ma[r.id] not in present_b)
    return ok / total


def test_motion_is_the_default():
    fa, fb = analyse_frame(figure()), analyse_frame(figure(3, 3))
    assert correspond(fa, fb).matching.method == "motion"


def test_shifted_cropped_and_scaled_frames():
    a = figure(h=200, w=240)
    big = cv2.resize(figure(h=200, w=240, thickness=2), None, fx=1.25, fy=1.25, interpolation=cv2.INTER_AREA)
    b = np.full_like(big, 255)
    b[: big.shape[0] - 20, 30:] = big[20:, : big.shape[1] - 30]  # shifted and cropped
    fa, fb = analyse_frame(a), analyse_frame(b)
    m = correspond(fa, fb).matching
    ia = probe_ids(fa.labeling)
    pa = {k: (r, c) for k, (r, c) in __import__("drawings").FIGURE_PROBES.items()}
    for name, (r, c) in pa.items():
        rb, cb = int(r * 1.25) - 20, int(c * 1.25) + 30
        assert m.a_to_b()[ia[name]] == fb.labeling.labels[rb, cb], name
    s = np.linalg.det(fb.labeling.labels.shape and correspond(fa, fb).matching and pair_of(fa, fb).motion.motion[:, :2])
    assert np.sqrt(s) == pytest.approx(1.25, abs=0.05)


@pytest.mark.parametrize("kind,seed,floor", [("ca", 1, 0.95), ("cb", 2, 0.85), ("cc", 3, 0.9), ("cd", 4, 0.8)])
def test_synthetic_cuts(kind, seed, floor):
    case = generate_case(kind, seed=seed, size=(360, 480))
    fa, fb = analyse_frame(np.array(case.a)), analyse_frame(np.array(case.b))
    m = correspond(fa, fb).matching
    assert truth_accuracy(fa, fb, m, np.array(case.parts_a), np.array(case.parts_b)) >= floor


def test_large_motion_beats_the_paper_on_a_rotating_limb():
    case = generate_case("cb", seed=5, size=(360, 480))
    fa, fb = analyse_frame(np.array(case.a)), analyse_frame(np.array(case.b))
    pf = pair_of(fa, fb)
    pa, pb = np.array(case.parts_a), np.array(case.parts_b)
    ours = truth_accuracy(fa, fb, correspond(fa, fb, features=pf).matching, pa, pb)
    paper = truth_accuracy(fa, fb, correspond(fa, fb, method="scd", features=pf).matching, pa, pb)
    assert ours > paper


def test_vanishing_area_is_reported_unmatched():
    a = figure()
    b = figure()
    cv2.circle(a, (170, 130), 12, (0, 0, 0), 2)  # a button only A has
    fa, fb = analyse_frame(a), analyse_frame(b)
    m = correspond(fa, fb).matching
    button = int(fa.labeling.labels[130, 170])
    assert m.a_to_b()[button] == 0
    assert len(m.pairs) == 6


def test_area_split_by_an_occluder_is_many_to_one():
    a = blank(120, 160)
    cv2.rectangle(a, (20, 30), (140, 90), (0, 0, 0), 2)
    b = a.copy()
    cv2.rectangle(b, (70, 10), (90, 110), (255, 255, 255), -1)  # a post in front
    cv2.rectangle(b, (70, 10), (90, 110), (0, 0, 0), 2)
    fa, fb = analyse_frame(a), analyse_frame(b)
    m = correspond(fa, fb).matching
    box = int(fa.labeling.labels[60, 40])
    left, right = int(fb.labeling.labels[60, 40]), int(fb.labeling.labels[60, 120])
    partners = {int(bb) for aa, bb in m.pairs.tolist() if aa == box}
    assert partners == {left, right}


def test_hundreds_of_small_areas():
    case = generate_many_areas(300, seed=1, size=(540, 960))
    fa, fb = analyse_frame(np.array(case.a)), analyse_frame(np.array(case.b))
    assert fa.labeling.n >= 250
    m = correspond(fa, fb).matching
    assert truth_accuracy(fa, fb, m, np.array(case.parts_a), np.array(case.parts_b)) >= 0.95


def test_colour_decides_between_look_alike_areas():
    def frame(red_at, blue_at):
        im = blank(120, 200)
        for (x, colour) in ((red_at, (230, 40, 40)), (blue_at, (40, 40, 230))):
            cv2.circle(im, (x, 60), 20, colour, -1)
            cv2.circle(im, (x, 60), 20, (0, 0, 0), 2)
        return im
    fa, fb = analyse_frame(frame(60, 140)), analyse_frame(frame(120, 80))  # they swap sides
    assert fa.labeling.n == 3 and fb.labeling.n == 3
    m = correspond(fa, fb).matching
    red_a, red_b = int(fa.labeling.labels[60, 60]), int(fb.labeling.labels[60, 120])
    assert m.a_to_b()[red_a] == red_b


def test_constraints_are_honoured_and_propagate():
    fa, fb = analyse_frame(figure()), analyse_frame(figure(6, 10))
    pf = pair_of(fa, fb)
    ia, ib = probe_ids(fa.labeling), probe_ids(fb.labeling, 6, 10)
    c = Constraints(
        forced=((ia["eye_l"], ib["eye_r"]),),
        forbidden=((ia["mouth"], ib["mouth"]),),
        unmatched_a=(ia["body"],),
    )
    m = match(fa.labeling, fb.labeling, pf, method="motion", constraints=c)
    pairs = {tuple(p) for p in m.pairs.tolist()}
    assert (ia["eye_l"], ib["eye_r"]) in pairs
    assert (ia["mouth"], ib["mouth"]) not in pairs
    assert ia["body"] not in m.pairs[:, 0]
    user = {tuple(p) for p, u in zip(m.pairs.tolist(), m.user.tolist()) if u}
    assert user == {(ia["eye_l"], ib["eye_r"])}
    # without the constraints, the same features give the right answer
    free = match(fa.labeling, fb.labeling, pf, method="motion")
    assert free.a_to_b()[ia["eye_l"]] == ib["eye_l"]


def test_params_validated():
    with pytest.raises(ValueError, match="no_match_cost: expected > 0, got 0"):
        MotionParams(no_match_cost=0)
