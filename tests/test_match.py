import cv2
import numpy as np
import pytest

from drawings import figure, probe_ids
from nakawari.match import Constraints, GreedyParams, Matching, match
from nakawari.pipeline import analyse_frame, correspond, pair_of


@pytest.fixture(scope="module")
def shifted():
    fa = analyse_frame(figure())
    fb = analyse_frame(figure(6, 10))
    return fa, fb, pair_of(fa, fb)


def truth(fa, fb):
    ia, ib = probe_ids(fa.labeling), probe_ids(fb.labeling, 6, 10)
    return {ia[k]: ib[k] for k in ia}


@pytest.mark.parametrize("method", ["s", "sc", "scd"])
def test_every_method_finds_a_shifted_figure(shifted, method):
    fa, fb, pf = shifted
    m = correspond(fa, fb, method=method, features=pf).matching
    a2b = m.a_to_b()
    want = truth(fa, fb)
    right = sum(a2b[a] == b for a, b in want.items())
    assert right >= (6 if method != "s" else 4)
    assert m.method == method
    assert len(set(m.pairs[:, 0].tolist())) == len(m.pairs)  # one to one
    assert len(set(m.pairs[:, 1].tolist())) == len(m.pairs)


def test_forced_and_forbidden_constraints_are_honoured(shifted):
    fa, fb, pf = shifted
    want = truth(fa, fb)
    ia, ib = probe_ids(fa.labeling), probe_ids(fb.labeling, 6, 10)
    wrong = (ia["eye_l"], ib["eye_r"])
    c = Constraints(forced=(wrong,), forbidden=((ia["head"], ib["head"]),), unmatched_b=(ib["mouth"],))
    m = correspond(fa, fb, method="scd", constraints=c, features=pf).matching
    pairs = {tuple(p) for p in m.pairs.tolist()}
    assert wrong in pairs
    assert m.user[[tuple(p) for p in m.pairs.tolist()].index(wrong)]
    assert (ia["head"], ib["head"]) not in pairs
    assert ib["mouth"] not in m.pairs[:, 1]
    assert m.a_to_b()[ia["body"]] == want[ia["body"]]


def test_constraints_are_validated(shifted):
    fa, fb, pf = shifted
    with pytest.raises(ValueError, match=r"constraints.forced: pair \(99, 1\) is out of range"):
        correspond(fa, fb, constraints=Constraints(forced=((99, 1),)), features=pf)
    with pytest.raises(ValueError, match="appears in two forced pairs"):
        correspond(fa, fb, constraints=Constraints(forced=((1, 1), (1, 2))), features=pf)


def test_bad_method_and_params():
    with pytest.raises(ValueError, match="method: expected one of"):
        fa = analyse_frame(figure())
        match(fa.labeling, fa.labeling, pair_of(fa, fa), method="nope")
    with pytest.raises(ValueError, match="angle_scale: expected > 0, got 0"):
        GreedyParams(angle_scale=0)


def test_identical_frames_match_exactly():
    fa = analyse_frame(figure())
    m = correspond(fa, fa, method="scd").matching
    assert np.array_equal(m.a_to_b()[1:], np.arange(1, fa.labeling.n + 1))


def test_akaze_counts_are_computed_once_per_frame(shifted):
    fa, fb, pf = shifted
    assert pf.matches.shape == (fa.labeling.n, fb.labeling.n)
    assert pf.ratio.max() <= 1.0 and pf.ratio.min() > 0
    assert len(fa.features.points) > 0


def test_matching_partner_lookup():
    m = Matching(pairs=np.array([[1, 2], [3, 1]]), scores=np.array([1.0, 2.0]), user=np.array([False, True]), n_a=3, n_b=2, method="x")
    assert m.a_to_b().tolist() == [0, 2, 0, 1]
    assert m.b_to_a().tolist() == [0, 3, 1]
