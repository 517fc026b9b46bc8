import cv2
import numpy as np
import pytest

from drawings import blank
from nakawari.depth import estimate_depth, find_junctions, junction_radius
from nakawari.label import label_areas


def _occluded_rect(disc_on_top: bool) -> np.ndarray:
    """A rectangle and a disc overlapping; whichever is drawn last is in front."""
    im = blank(140, 180)
    rect = lambda: (cv2.rectangle(im, (20, 30), (90, 110), (255, 255, 255), -1), cv2.rectangle(im, (20, 30), (90, 110), (0, 0, 0), 2))
    disc = lambda: (cv2.circle(im, (95, 70), 30, (255, 255, 255), -1), cv2.circle(im, (95, 70), 30, (0, 0, 0), 2))
    (rect(), disc()) if disc_on_top else (disc(), rect())
    return im


@pytest.mark.parametrize("disc_on_top", [True, False])
def test_occluder_is_in_front(disc_on_top):
    lab = label_areas(_occluded_rect(disc_on_top))
    d = estimate_depth(lab)
    rect = int(lab.labels[70, 40])
    disc = int(lab.labels[70, 115])
    expected = 1 if disc_on_top else -1
    assert d.relation(disc, rect) == expected
    assert d.relation(rect, disc) == -expected
    assert len(d.junctions) >= 2
    k = [tuple(r) for r in d.front.tolist()].index((disc, rect) if disc_on_top else (rect, disc))
    assert 0 < d.confidence[k] <= 1


def test_radius_follows_the_paper():
    lab = label_areas(_occluded_rect(True))
    h, w = lab.labels.shape
    bg = lab.regions[lab.background - 1].area
    assert junction_radius(lab) == pytest.approx(np.sqrt(2 * (h * w - bg) / 10000))


def test_junctions_of_a_cross_and_a_plain_line():
    m = np.zeros((41, 41), bool)
    m[20, :] = True
    assert len(find_junctions(m)) == 0
    m[:, 20] = True
    j = find_junctions(m)
    assert len(j) == 1 and np.allclose(j[0], (20, 20), atol=1.5)


def test_empty_and_degenerate():
    assert find_junctions(np.zeros((10, 10), bool)).shape == (0, 2)
    im = blank(30, 30)
    im[15, :] = 0  # two areas, no junction: nothing known
    d = estimate_depth(label_areas(im))
    assert d.front.shape == (0, 2) and d.relation(1, 2) == 0
