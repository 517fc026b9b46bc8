import cv2
import numpy as np
import pytest

from drawings import blank, figure, probe_ids
from nakawari.label import PRESETS, LabelParams, close_gaps, estimate_line_width, label_areas, line_mask


def test_figure_has_known_areas_and_background():
    lab = label_areas(figure())
    ids = probe_ids(lab)
    assert lab.n == 6
    assert len(set(ids.values())) == 6
    assert lab.background == ids["background"]
    assert lab.regions[lab.background - 1].is_background
    assert sum(r.is_background for r in lab.regions) == 1


def test_region_properties_are_exact_on_a_square():
    im = blank(60, 80)
    im[10, 10:51] = im[40, 10:51] = 0
    im[10:41, 10] = im[10:41, 50] = 0
    lab = label_areas(im, params=LabelParams(median=1, max_gap=0))
    inside = lab.regions[int(lab.labels[25, 30]) - 1]
    assert inside.area == 29 * 39
    assert inside.bbox == (11, 11, 40, 50)
    assert inside.centroid == pytest.approx((25.0, 30.0))
    assert inside.color == pytest.approx((255.0, 255.0, 255.0))


def test_adjacency_lengths_and_angles():
    lab = label_areas(figure())
    ids = probe_ids(lab)
    nb_head = set(lab.neighbours(ids["head"]).tolist())
    assert nb_head == {ids["background"], ids["eye_l"], ids["eye_r"], ids["mouth"]}
    assert ids["body"] not in nb_head
    row = [r for r in lab.adjacency.tolist() if r[:2] == sorted([ids["head"], ids["eye_l"]])][0]
    assert 30 < row[2] < 70  # about the eye's circumference (2 pi 7 = 44)
    # eye_r lies to the right of eye_l: angle 0 deg; the mouth lies below the head centre
    assert lab.angle(ids["eye_l"], ids["eye_r"]) == pytest.approx(0.0, abs=3)
    assert lab.angle(ids["eye_l"], ids["mouth"]) == pytest.approx(360 - 60, abs=15)


def test_filled_covers_every_pixel_and_agrees_with_labels():
    lab = label_areas(figure())
    assert (lab.filled > 0).all()
    on = lab.labels > 0
    assert np.array_equal(lab.filled[on], lab.labels[on])


def test_paper_preset_erases_thin_lines_default_keeps_them():
    im = figure(thickness=1)
    with pytest.raises(ValueError, match="no line pixels"):
        label_areas(im, params=PRESETS["paper"])  # the 5x5 median erases 1 px lines
    assert label_areas(im).n == 6
    assert label_areas(figure(thickness=4), params=PRESETS["paper"]).n == 6


def test_coloured_lines_count_as_lines_in_default_only_if_light_in_gray():
    im = blank(60, 80)
    cv2.rectangle(im, (10, 10), (70, 50), (0, 0, 0), 1)
    im[30, 11:70] = (255, 255, 0)  # a yellow shade line: grey value 226 > 220
    assert label_areas(im).n == 3
    assert label_areas(im, params=LabelParams(channel="gray")).n == 2


def test_gaps_are_closed_up_to_max_gap():
    im = blank(80, 80)
    cv2.rectangle(im, (10, 10), (70, 70), (0, 0, 0), 2)
    im[9:13, 35:45] = 255  # a 10 px gap in the top side
    assert label_areas(im, params=LabelParams(max_gap=0)).n == 1
    assert label_areas(im, params=LabelParams(max_gap=16)).n == 2
    assert label_areas(im, params=LabelParams(max_gap=6)).n == 1


def test_close_gaps_keeps_small_enclosed_areas():
    m = np.zeros((60, 60), bool)
    m[5, 5:55] = m[54, 5:55] = m[5:55, 5] = m[5:55, 54] = True
    m[28:33, 28] = m[28:33, 32] = m[28, 28:33] = m[32, 28:33] = True  # a 3x3 hole
    lab = close_gaps(m, max_gap=32)
    assert lab.max() == 3
    assert lab[30, 30] not in (lab[1, 1], lab[15, 15])


def test_line_width_estimate():
    for t in (1, 3, 5):
        m = np.zeros((40, 40), bool)
        m[:, 20 : 20 + t] = True
        assert estimate_line_width(m) == pytest.approx(t, abs=0.6)


def test_median_scales_with_line_width():
    noisy = figure(thickness=5)
    rng = np.random.default_rng(0)
    speck = rng.random(noisy.shape[:2]) < 0.002
    noisy[speck] = 0
    line, width = line_mask(noisy, PRESETS["default"])
    assert width >= 3
    assert label_areas(noisy).n == 6


# named edge cases, as in every stage's tests -------------------------------------------

def test_empty_image_is_rejected():
    with pytest.raises(ValueError, match="image: expected a non-empty"):
        label_areas(np.zeros((0, 0, 3), np.uint8))


def test_all_white_is_rejected():
    with pytest.raises(ValueError, match="no line pixels"):
        label_areas(blank())


def test_all_black_is_rejected():
    with pytest.raises(ValueError, match="no closed areas"):
        label_areas(np.zeros((30, 30, 3), np.uint8))


def test_wrong_dtype_and_channels_are_rejected():
    with pytest.raises(ValueError, match="uint8"):
        label_areas(np.zeros((10, 10, 3), np.float32))
    with pytest.raises(ValueError, match="3 channels"):
        label_areas(np.zeros((10, 10, 4), np.uint8))


def test_degenerate_single_line():
    im = blank(20, 20)
    im[10, :] = 0
    lab = label_areas(im)
    assert lab.n == 2
    assert lab.adjacency.shape == (1, 3)


def test_huge_number_of_areas():
    im = blank(400, 400)
    im[::8, :] = 0
    im[:, ::8] = 0
    lab = label_areas(im, params=LabelParams(max_gap=0))
    assert lab.n == 50 * 50  # lines at 0, 8, ..., 392; the cells after 392 are 7 px wide
    assert lab.labels.max() == lab.n


def test_params_are_validated_with_the_parameter_name():
    with pytest.raises(ValueError, match="median: expected an odd int"):
        LabelParams(median=4)
    with pytest.raises(ValueError, match="threshold: expected 1..255, got 300"):
        LabelParams(threshold=300)
    with pytest.raises(ValueError, match="max_gap"):
        LabelParams(max_gap=-1)


def test_deterministic():
    a = label_areas(figure(3, 4))
    b = label_areas(figure(3, 4))
    assert np.array_equal(a.labels, b.labels) and np.array_equal(a.adjacency, b.adjacency)
