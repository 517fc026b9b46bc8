"""Every method end to end on every consecutive pair of ../shared/data/real (read in place;
skipped where the data is absent). Accuracy figures live in docs/benchmarks.md; this only
checks that each method runs, honours one-to-one where it should, and beats chance."""

import numpy as np
import pytest

from nakawari.evaluate import colour_transfer_accuracy
from nakawari.io import read_image
from nakawari.match import METHODS
from nakawari.pipeline import analyse_frame, correspond, pair_of


def _pairs(data_dir):
    for ds in ("dog", "cels"):
        frames = sorted((data_dir / "real" / ds / "line").glob("*.png"))
        for a, b in zip(frames[:-1], frames[1:]):
            yield ds, a, b


def test_every_method_on_every_real_pair(data_dir):
    seen = 0
    for ds, a, b in _pairs(data_dir):
        fa, fb = analyse_frame(read_image(a)), analyse_frame(read_image(b))
        pf = pair_of(fa, fb)
        gt_a = read_image(a.parent.parent / "gt" / a.name)
        gt_b = read_image(b.parent.parent / "gt" / b.name)
        for method in METHODS:
            m = correspond(fa, fb, method=method, features=pf).matching
            assert len(m.pairs) >= 0.5 * min(fa.labeling.n, fb.labeling.n), (ds, a.name, method)
            if method != "motion":  # the paper's matchers are one to one
                assert len(set(m.pairs[:, 0].tolist())) == len(m.pairs)
            acc = colour_transfer_accuracy(fa.labeling.labels, gt_a, fb.labeling.labels, gt_b, m)
            assert acc.mean > (0.3 if method == "s" else 0.5), (ds, a.name, method, acc.mean)
        seen += 1
    assert seen == 14
