"""Tests of nakawari.synth (synthetic keyframe pairs) and its disk writer."""

from __future__ import annotations

import json

import cv2
import numpy as np
import pytest
from PIL import Image

from nakawari.io._synth import read_case, write_case
from nakawari.synth import (
    DEGRADATIONS,
    KINDS,
    SynthCase,
    generate_case,
    generate_many_areas,
    generate_suite,
    stroke_pairs,
)

SMALL = (360, 480)
_CACHE: dict[tuple, SynthCase] = {}


def case(kind: str, seed: int = 0, size=SMALL, degradations=()) -> SynthCase:
    key = (kind, seed, size, degradations)
    if key not in _CACHE:
        _CACHE[key] = generate_case(kind, seed=seed, size=size, degradations=degradations)
    return _CACHE[key]


def centroids(parts: np.ndarray) -> dict[int, tuple[np.ndarray, int]]:
    ids = parts.ravel()
    rr, cc = np.indices(parts.shape)
    n = np.bincount(ids)
    sr = np.bincount(ids, weights=rr.ravel())
    sc = np.bincount(ids, weights=cc.ravel())
    return {i: (np.array([sr[i] / n[i], sc[i] / n[i]]), int(n[i])) for i in np.nonzero(n)[0] if i > 1}


def mean_motion(c: SynthCase) -> float:
    ca, cb = centroids(c.parts_a), centroids(c.parts_b)
    common = sorted(set(ca) & set(cb))
    return float(np.mean([np.linalg.norm(cb[i][0] - ca[i][0]) for i in common]))


def unoccluded(c: SynthCase) -> list[int]:
    """Parts with about the same visible area in A and B (so their centroid is rigid)."""
    ca, cb = centroids(c.parts_a), centroids(c.parts_b)
    out = []
    for i in sorted(set(ca) & set(cb)):
        det = abs(np.linalg.det(c.transforms_ab[i][:, :2]))  # area scale of the motion
        if ca[i][1] > 150 and 0.93 < cb[i][1] / (ca[i][1] * det) < 1.07:
            out.append(i)
    return out


# --------------------------------------------------------------------- determinism


def test_same_seed_gives_identical_arrays_and_other_seed_differs():
    degr = ("shade", "crop", "width", "gaps", "scan", "jpeg")
    x = generate_case("cd", seed=11, size=(240, 320), degradations=degr)
    y = generate_case("cd", seed=11, size=(240, 320), degradations=degr)
    z = generate_case("cd", seed=12, size=(240, 320), degradations=degr)
    for name in ("a", "b", "middle", "parts_a", "parts_b", "parts_middle"):
        assert np.array_equal(getattr(x, name), getattr(y, name)), name
    assert x.part_names == y.part_names and x.stroke_truth == y.stroke_truth
    assert all(np.array_equal(x.transforms_ab[k], y.transforms_ab[k]) for k in x.transforms_ab)
    assert not np.array_equal(x.a, z.a)
    assert not np.array_equal(x.parts_b, z.parts_b)


def test_degradations_do_not_move_the_character():
    clean = case("cb", 4)
    noisy = case("cb", 4, degradations=("scan", "jpeg"))
    assert np.array_equal(clean.parts_a, noisy.parts_a)
    assert np.array_equal(clean.parts_b, noisy.parts_b)
    assert not np.array_equal(clean.a, noisy.a)


def test_arrays_are_read_only_and_typed():
    c = case("ca")
    assert c.a.shape == (*SMALL, 3) and c.a.dtype == np.uint8
    assert c.parts_a.shape == SMALL and c.parts_a.dtype == np.int32
    with pytest.raises(ValueError):
        c.parts_a[0, 0] = 5
    assert c.part_names[0] == "line" and c.part_names[1] == "background"
    assert len(set(c.part_names)) == len(c.part_names)


# ----------------------------------------------------------- parts versus the lines


@pytest.mark.parametrize("kind", KINDS)
def test_parts_are_the_closed_areas_of_the_line_art(kind):
    c = case(kind, 2)
    for img, parts in ((c.a, c.parts_a), (c.b, c.parts_b), (c.middle, c.parts_middle)):
        line = img.mean(axis=2) < 128
        assert np.array_equal(line, parts == 0)
        assert parts.min() == 0 and (parts[~line] > 0).all()
        n, lab = cv2.connectedComponents((~line).astype(np.uint8), connectivity=8)
        # every 8-connected closed area carries exactly one part id
        lo = np.full(n, np.iinfo(np.int32).max)
        hi = np.zeros(n, dtype=np.int64)
        np.minimum.at(lo, lab[~line], parts[~line])
        np.maximum.at(hi, lab[~line], parts[~line])
        assert np.array_equal(lo[1:], hi[1:])
        # the character has about 30-60 closed areas and no area below 10 px
        areas = np.bincount(cv2.connectedComponents((~line).astype(np.uint8), connectivity=4)[1].ravel())
        assert 30 <= n - 1 <= 70
        assert areas[1:].min() >= 10
        assert (parts == 1).sum() > 0.4 * parts.size  # background


def test_default_size_case_has_many_areas_and_thin_lines():
    c = generate_case("ca", seed=0)
    assert c.a.shape == (720, 960, 3) and c.line_width == pytest.approx(3.0)
    n = cv2.connectedComponents((c.parts_a > 0).astype(np.uint8), connectivity=4)[0] - 1
    assert 35 <= n <= 65
    present = set(np.unique(c.parts_a).tolist()) - {0}
    names = {c.part_names[i] for i in present}
    for want in ("background", "head", "hair_back", "fringe_1", "fringe_2", "eye_white_left",
                 "iris_right", "pupil_left", "torso", "collar_left", "belt", "upper_arm_left",
                 "lower_arm_right", "hand_left", "upper_leg_right", "lower_leg_left", "foot_right"):  # fmt: skip
        assert want in names, want
    # lines are about 3 px wide: line pixels / (half the boundary length) is close to 3
    line = c.parts_a == 0
    thin = cv2.erode(line.astype(np.uint8), np.ones((5, 5), np.uint8))
    assert thin.sum() < 0.02 * line.sum()


# ------------------------------------------------------------------- ids and kinds


def test_part_ids_are_stable_across_frames():
    c = case("ca", 7, size=(720, 960))
    pa = set(np.unique(c.parts_a).tolist())
    pb = set(np.unique(c.parts_b).tolist())
    assert pa == pb
    small = case("ca", 5)
    na, nb = np.bincount(small.parts_a.ravel()), np.bincount(small.parts_b.ravel())
    n = max(na.size, nb.size)
    na, nb = np.pad(na, (0, n - na.size)), np.pad(nb, (0, n - nb.size))
    assert ((na >= 40) <= (nb > 0)).all() and ((nb >= 40) <= (na > 0)).all()
    d = case("cd", 5)
    pa, pb = set(np.unique(d.parts_a).tolist()), set(np.unique(d.parts_b).tolist())
    assert len(pa & pb) >= 0.9 * len(pa | pb)
    assert d.part_names == case("cd", 6).part_names  # same semantic ids in every case


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_kind_motion_sizes(seed):
    assert mean_motion(case("ca", seed)) < 6.0
    assert mean_motion(case("cc", seed)) < 8.0
    assert mean_motion(case("cb", seed)) > 20.0  # 360x480: a quarter of the default px
    assert mean_motion(case("cd", seed)) > 15.0


def test_kind_motion_at_default_size():
    assert mean_motion(case("ca", 7, size=(720, 960))) < 12.0
    assert mean_motion(case("cb", 7, size=(720, 960))) > 40.0


def _swapped(c: SynthCase) -> set[tuple[str, str]]:
    pos_a = {p: i for i, p in enumerate(c.depth_order_a)}
    pos_b = {p: i for i, p in enumerate(c.depth_order_b)}
    out = set()
    for p in pos_a:
        for q in pos_a:
            if pos_a[p] < pos_a[q] and pos_b[p] > pos_b[q]:
                out.add((c.part_names[p], c.part_names[q]))
    return out


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_depth_order_changes_only_for_cc_and_cd(seed):
    for kind in ("ca", "cb"):
        c = case(kind, seed)
        assert c.depth_order_a == c.depth_order_b
    for kind in ("cc", "cd"):
        c = case(kind, seed)
        assert sorted(c.depth_order_a) == sorted(c.depth_order_b) == list(range(1, len(c.part_names)))
        swapped = _swapped(c)
        torso = {(p, q) for p, q in swapped if "torso" in (p, q)}
        assert any("lower_arm" in p + q for p, q in torso), swapped
        # the crossing forearm really overlaps the torso: it is much more visible in front
        side = "left" if any("arm_left" in p + q for p, q in torso) else "right"
        fid = c.part_names.index(f"lower_arm_{side}")
        front_a = c.depth_order_a.index(fid) > c.depth_order_a.index(c.part_names.index("torso"))
        na, nb = (c.parts_a == fid).sum(), (c.parts_b == fid).sum()
        assert (na > 1.4 * nb) if front_a else (nb > 1.4 * na), (na, nb)


def test_transforms_ab_map_part_centroids():
    for kind, seed in (("ca", 1), ("cb", 1), ("cb", 2), ("cd", 3)):
        c = case(kind, seed)
        ca, cb = centroids(c.parts_a), centroids(c.parts_b)
        ids = unoccluded(c)
        assert len(ids) >= 10
        errs = []
        for i in ids:
            m = c.transforms_ab[i]
            assert m.shape == (2, 3) and m.dtype == np.float64
            errs.append(np.linalg.norm(m[:, :2] @ ca[i][0] + m[:, 2] - cb[i][0]))
        # a few parts keep their area by chance while being occluded differently
        assert np.median(errs) < 1.0 and np.mean(np.array(errs) < 2.5) > 0.8, (kind, errs)
        assert np.allclose(c.transforms_ab[1], np.eye(2, 3))
        assert set(c.transforms_ab) == set(range(1, len(c.part_names)))


def test_middle_is_between_a_and_b():
    c = case("cb", 3)
    ca, cb, cm = centroids(c.parts_a), centroids(c.parts_b), centroids(c.parts_middle)
    errs, moves = [], []
    for i in unoccluded(c):
        if i in cm:
            errs.append(np.linalg.norm(cm[i][0] - (ca[i][0] + cb[i][0]) / 2))
            moves.append(np.linalg.norm(cb[i][0] - ca[i][0]))
    assert np.median(moves) > 15.0
    assert np.median(errs) < 0.25 * np.median(moves) + 2.0
    assert not np.array_equal(c.parts_middle, c.parts_a)
    assert not np.array_equal(c.parts_middle, c.parts_b)


# ---------------------------------------------------------------------- strokes


def _near(parts: np.ndarray, p: int, q: int, gap: float) -> bool:
    r = int(np.ceil(gap))  # the path through the line is at least the straight distance
    disc = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * r + 1, 2 * r + 1))
    grown = cv2.dilate((parts == p).astype(np.uint8), disc)
    return bool((grown.astype(bool) & (parts == q)).any())


@pytest.mark.parametrize("kind", ["ca", "cd"])
def test_stroke_truth_pairs_are_adjacent_in_both_frames(kind):
    c = case(kind, 1)
    assert len(c.stroke_truth) >= 40
    assert list(c.stroke_truth) == sorted(set(c.stroke_truth))
    assert set(c.stroke_truth) == stroke_pairs(c.parts_a, max_gap=c.stroke_gap) & stroke_pairs(
        c.parts_b, max_gap=c.stroke_gap
    )
    for p, q in c.stroke_truth:
        assert 0 < p < q < len(c.part_names)
        assert _near(c.parts_a, p, q, c.stroke_gap) and _near(c.parts_b, p, q, c.stroke_gap)
    if kind == "ca":
        names = {(c.part_names[p], c.part_names[q]) for p, q in c.stroke_truth}
        for pair in (("torso", "belt"), ("belt", "buckle"), ("head", "mouth"), ("background", "hair_back")):
            assert pair in names or pair[::-1] in names, pair


def test_stroke_truth_at_default_size_has_the_face_details():
    c = case("ca", 7, size=(720, 960))
    names = {(c.part_names[p], c.part_names[q]) for p, q in c.stroke_truth}
    for pair in (("iris_left", "pupil_left"), ("iris_right", "pupil_right"), ("eye_white_left", "iris_left"),
                 ("fringe_1", "fringe_2"), ("collar_left", "collar_right"), ("sleeve_left", "upper_arm_left")):  # fmt: skip
        assert pair in names or pair[::-1] in names, pair


def test_stroke_pairs_small_example():
    parts = np.array(
        [
            [2, 2, 0, 0, 3, 3, 0, 0, 0, 0, 0, 0, 4],
            [2, 2, 0, 0, 3, 3, 0, 0, 0, 0, 0, 0, 4],
            [2, 2, 0, 0, 3, 3, 0, 0, 0, 0, 0, 0, 4],
        ],
        dtype=np.int32,
    )
    assert stroke_pairs(parts) == frozenset({(2, 3)})  # 3..4 are 7 px apart
    assert stroke_pairs(parts, max_gap=8.0) == frozenset({(2, 3), (3, 4)})
    assert stroke_pairs(np.array([[5, 5, 6]])) == frozenset({(5, 6)})
    assert stroke_pairs(np.zeros((3, 3), dtype=np.int32)) == frozenset()
    with pytest.raises(ValueError, match="parts"):
        stroke_pairs(np.zeros((3, 3), dtype=np.float32))


# ------------------------------------------------------------------ degradations


def test_each_degradation_runs_and_does_what_it_says():
    clean = case("ca", 8)
    n_clean = cv2.connectedComponents((clean.parts_a > 0).astype(np.uint8), connectivity=4)[0]
    for d in DEGRADATIONS:
        c = case("ca", 8, degradations=(d,))
        assert c.degradations == (d,)
        assert c.a.shape == clean.a.shape and c.parts_a.shape == clean.parts_a.shape
        assert not np.array_equal(c.a, clean.a), d
        if d == "shade":
            extra = [n for n in c.part_names if n.endswith((".shade", ".highlight"))]
            assert len(extra) >= 6 and c.part_names[: len(clean.part_names)] == clean.part_names
            blue = (c.a[:, :, 0] == 0) & (c.a[:, :, 1] == 0) & (c.a[:, :, 2] == 255)
            assert blue.sum() > 50
            present = {c.part_names[i] for i in np.unique(c.parts_a)}
            assert len(present & set(extra)) >= 4
            sid = c.part_names.index(sorted(present & set(extra))[0])
            assert sid in c.depth_order_a and sid in c.transforms_ab
        elif d == "crop":
            assert not np.array_equal(c.parts_b, clean.parts_b)
            s = c.transforms_ab[c.part_names.index("torso")]
            s0 = clean.transforms_ab[clean.part_names.index("torso")]
            assert abs(np.linalg.det(s[:, :2]) - np.linalg.det(s0[:, :2])) > 0.05  # zoom differs
        elif d == "width":
            assert not np.array_equal(c.parts_a > 0, clean.parts_a > 0)
            assert c.stroke_gap > clean.stroke_gap
        elif d == "gaps":
            n = cv2.connectedComponents((c.parts_a > 0).astype(np.uint8), connectivity=4)[0]
            assert n < n_clean - 3  # gaps merge closed areas
            keep = clean.parts_a > 0  # gaps only remove ink: closed-area pixels keep their ids
            assert np.array_equal(c.parts_a[keep], clean.parts_a[keep])
            assert (c.parts_a[~keep] > 0).sum() > 20
            assert np.array_equal(c.middle, clean.middle)  # the middle stays clean
        elif d == "scan":
            assert np.array_equal(c.parts_a, clean.parts_a)
            assert c.a[clean.parts_a == 1].mean() < 252.0
            assert np.unique(c.a[clean.parts_a == 1]).size > 5
        elif d == "jpeg":
            assert np.array_equal(c.parts_a, clean.parts_a)
            assert 0 < np.abs(c.a.astype(int) - clean.a.astype(int)).mean() < 8


def test_all_degradations_together_keep_ids_consistent():
    c = case("cc", 9, degradations=tuple(reversed(DEGRADATIONS)))
    assert c.degradations == DEGRADATIONS  # recorded in canonical order
    pa, pb = set(np.unique(c.parts_a).tolist()), set(np.unique(c.parts_b).tolist())
    assert len(pa & pb) >= 0.8 * len(pa | pb)
    assert len(c.stroke_truth) > 30


# --------------------------------------------------------------------- validation


@pytest.mark.parametrize(
    ("kwargs", "param"),
    [
        ({"kind": "ce", "seed": 0}, "kind"),
        ({"kind": 3, "seed": 0}, "kind"),
        ({"kind": "ca", "seed": -1}, "seed"),
        ({"kind": "ca", "seed": 1.5}, "seed"),
        ({"kind": "ca", "seed": 0, "size": (10, 10)}, "size"),
        ({"kind": "ca", "seed": 0, "size": (720,)}, "size"),
        ({"kind": "ca", "seed": 0, "size": (720.0, 960)}, "size"),
        ({"kind": "ca", "seed": 0, "degradations": ("blur",)}, "degradations"),
        ({"kind": "ca", "seed": 0, "degradations": "scan"}, "degradations"),
        ({"kind": "ca", "seed": 0, "degradations": ("scan", "scan")}, "degradations"),
        ({"kind": "ca", "seed": 0, "line_width": 0.1}, "line_width"),
    ],
)
def test_bad_arguments_name_the_parameter(kwargs, param):
    kind = kwargs.pop("kind")
    with pytest.raises(ValueError, match=rf"^{param}: expected"):
        generate_case(kind, **kwargs)


def test_suite_and_many_validation():
    with pytest.raises(ValueError, match="^kind: expected"):
        generate_suite("many", count=1)
    with pytest.raises(ValueError, match="^count: expected"):
        generate_suite("ca", count=-1)
    with pytest.raises(ValueError, match="^n_areas: expected"):
        generate_many_areas(1, seed=0)
    with pytest.raises(ValueError, match="^n_areas: expected at most"):
        generate_many_areas(5000, seed=0, size=(200, 200))
    with pytest.raises(ValueError, match="^size: expected"):
        generate_many_areas(50, seed=0, size=(20, 5000))


def test_generate_suite_uses_consecutive_seeds():
    cases = list(generate_suite("cb", count=3, seed=4, size=(120, 160)))
    assert [c.seed for c in cases] == [4, 5, 6]
    assert all(c.kind == "cb" for c in cases)
    again = generate_case("cb", seed=5, size=(120, 160))
    assert np.array_equal(cases[1].b, again.b)


# ------------------------------------------------------------------- many areas


def test_many_areas_count_and_motion():
    c = generate_many_areas(200, seed=0, size=SMALL)
    assert c.kind == "many"
    for parts in (c.parts_a, c.parts_b):
        n = cv2.connectedComponents((parts > 0).astype(np.uint8), connectivity=4)[0] - 1
        assert 150 <= n <= 250
    assert not np.array_equal(c.parts_a, c.parts_b)
    assert len(c.stroke_truth) > 300
    line = c.a.mean(axis=2) < 128
    assert np.array_equal(line, c.parts_a == 0)
    ids = unoccluded(c)
    ca, cb = centroids(c.parts_a), centroids(c.parts_b)
    errs = [np.linalg.norm(c.transforms_ab[i][:, :2] @ ca[i][0] + c.transforms_ab[i][:, 2] - cb[i][0]) for i in ids]
    assert len(ids) > 50 and np.median(errs) < 1.0
    d = generate_many_areas(200, seed=0, size=SMALL)
    assert np.array_equal(c.b, d.b)
    assert not np.array_equal(c.a, generate_many_areas(200, seed=1, size=SMALL).a)


# ------------------------------------------------------------------------- disk


def test_write_and_read_case_round_trip(tmp_path):
    c = case("cd", 3, degradations=("shade", "jpeg"))
    out = tmp_path / "new" / "case"
    write_case(c, out)
    names = sorted(p.name for p in out.iterdir())
    assert names == sorted(["a.png", "b.png", "middle.png", "parts_a.png", "parts_b.png",
                            "parts_middle.png", "truth.json"])  # fmt: skip
    with Image.open(out / "parts_b.png") as im:
        assert im.mode in ("I;16", "I;16B", "I;16L", "I")
        assert np.array_equal(np.asarray(im).astype(np.int32), c.parts_b)
    truth = json.loads((out / "truth.json").read_text())
    assert truth["coordinates"] == "row-col" and truth["kind"] == "cd" and truth["size"] == [360, 480]
    back = read_case(out)
    for name in ("a", "b", "middle", "parts_a", "parts_b", "parts_middle"):
        x, y = getattr(c, name), getattr(back, name)
        assert x.dtype == y.dtype and np.array_equal(x, y), name
    for name in ("part_names", "stroke_truth", "depth_order_a", "depth_order_b", "kind", "seed",
                 "degradations", "size", "line_width", "stroke_gap"):  # fmt: skip
        assert getattr(c, name) == getattr(back, name), name
    assert set(back.transforms_ab) == set(c.transforms_ab)
    assert all(np.array_equal(back.transforms_ab[k], c.transforms_ab[k]) for k in c.transforms_ab)
    write_case(back, out)  # rewriting over an existing folder works and is byte-identical
    assert json.loads((out / "truth.json").read_text()) == truth


def test_read_case_errors(tmp_path):
    from nakawari.io._images import InputError

    with pytest.raises(InputError, match="truth.json"):
        read_case(tmp_path)
    (tmp_path / "truth.json").write_text(json.dumps({"format": "other"}))
    with pytest.raises(InputError, match="not a nakawari synth case"):
        read_case(tmp_path)
    with pytest.raises(ValueError, match="^case: expected"):
        write_case("not a case", tmp_path)  # type: ignore[arg-type]
