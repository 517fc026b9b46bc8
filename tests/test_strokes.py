import cv2
import numpy as np
import pytest

from drawings import blank, figure, probe_ids
from nakawari.label import label_areas
from nakawari.pipeline import analyse_frame, correspond
from nakawari.strokes import trace_strokes


def test_square_is_one_closed_stroke_along_the_line_middle():
    im = blank(60, 60)
    im[10:13, 10:50] = im[47:50, 10:50] = 0
    im[10:50, 10:13] = im[10:50, 47:50] = 0  # 3 px lines
    lab = label_areas(im)
    (s,) = trace_strokes(lab)
    assert s.regions == (1, 2)
    assert s.length > 0.8 * 4 * 37
    # points lie on the drawn line, near its middle (rows/cols 11 or 48)
    d = np.minimum.reduce([np.abs(s.points[:, 0] - 11), np.abs(s.points[:, 0] - 48), np.abs(s.points[:, 1] - 11), np.abs(s.points[:, 1] - 48)])
    assert np.percentile(d, 90) <= 1.0
    assert np.median(s.widths) == pytest.approx(3, abs=1)


def test_open_wrinkle_line_is_an_open_stroke():
    im = blank(80, 80)
    im[10, 10:70] = im[70, 10:70] = 0
    im[10:71, 10] = im[10:71, 70] = 0
    im[40, 25:55] = 0  # a wrinkle inside, touching nothing
    strokes = trace_strokes(label_areas(im))
    open_ = [s for s in strokes if s.is_open]
    assert len(open_) == 1
    assert open_[0].regions[0] == open_[0].regions[1]
    assert open_[0].length == pytest.approx(29, abs=4)


def test_stroke_correspondence_follows_area_matches():
    fa, fb = analyse_frame(figure()), analyse_frame(figure(6, 10))
    c = correspond(fa, fb, method="sc")
    ia, ib = probe_ids(fa.labeling), probe_ids(fb.labeling, 6, 10)
    by_a = {s.id: s for s in fa.strokes}
    by_b = {s.id: s for s in fb.strokes}
    a2b = c.matching.a_to_b()
    assert len(c.strokes.pairs) >= 5
    for sa, sb in c.strokes.pairs.tolist():
        i, j = by_a[sa].regions
        assert tuple(sorted((a2b[i], a2b[j]))) == by_b[sb].regions
    eye = [s for s in fa.strokes if set(s.regions) == {ia["head"], ia["eye_l"]}][0]
    partner = dict(c.strokes.pairs.tolist())[eye.id]
    assert set(by_b[partner].regions) == {ib["head"], ib["eye_l"]}


def test_deterministic_tracing():
    a = trace_strokes(label_areas(figure()))
    b = trace_strokes(label_areas(figure()))
    assert len(a) == len(b) and all(np.array_equal(x.points, y.points) for x, y in zip(a, b))


def test_split_boundary_pieces_pair_by_the_limbs_motion_not_the_background():
    """A bar whose outline is cut in two by two knobs on it; the bar jumps far right.
    The background's centroid barely moves, so only the bar's own motion keeps the
    left piece with the left piece."""
    def frame(dc):
        im = blank(120, 400)
        cv2.rectangle(im, (10 + dc, 50), (130 + dc, 80), (0, 0, 0), 2)
        for x in (40, 100):
            cv2.circle(im, (x + dc, 50), 10, (255, 255, 255), -1)
            cv2.circle(im, (x + dc, 50), 10, (0, 0, 0), 2)
        return im
    fa, fb = analyse_frame(frame(0)), analyse_frame(frame(250))
    c = correspond(fa, fb, method="motion")
    bar_a, bar_b = int(fa.labeling.labels[70, 40]), int(fb.labeling.labels[70, 290])
    bg_a, bg_b = fa.labeling.background, fb.labeling.background
    pieces_a = [s for s in fa.strokes if set(s.regions) == {bar_a, bg_a}]
    assert len(pieces_a) >= 2
    by_b = {s.id: s for s in fb.strokes}
    pairs = dict(c.strokes.pairs.tolist())
    for s in pieces_a:
        partner = by_b[pairs[s.id]]
        assert abs(np.median(partner.points[:, 1]) - 250 - np.median(s.points[:, 1])) < 15
