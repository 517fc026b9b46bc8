"""Inbetweening: vertex correspondence, motion on arcs, timing, unmatched strokes, rendering."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from nakawari.inbetween import (
    StrokeFrame,
    align_pair,
    exposure,
    frame_times,
    interpolate,
    interpolate_similarity,
    parse_spacing,
    plan_inbetween,
    render_frame,
)
from nakawari.inbetween._motion import apply
from nakawari.pipeline import analyse_frame, correspond

PIVOT = np.array([60.0, 66.0])  # shoulder (row, col)


def arm_image(angle_deg: float, *, extra: bool = False) -> np.ndarray:
    """A body (rectangle) with an arm 100 px long rotated ``angle_deg`` about the shoulder."""
    im = np.full((200, 200, 3), 255, np.uint8)
    cv2.rectangle(im, (20, 40), (66, 170), (0, 0, 0), 2)
    th = np.radians(angle_deg)
    d = np.array([np.sin(th), np.cos(th)])
    n = np.array([d[1], -d[0]])
    base = PIVOT - 6 * d
    poly = np.array([base + 9 * n, base + 100 * d + 9 * n, base + 100 * d - 9 * n, base - 9 * n])
    xy = np.rint(poly[:, ::-1]).astype(np.int32)  # (x, y) at the cv2 call
    cv2.fillPoly(im, [xy], (255, 255, 255))
    cv2.polylines(im, [xy], True, (0, 0, 0), 2)
    if extra:  # a closed box only in this frame: its stroke is unmatched
        cv2.rectangle(im, (30, 120), (50, 150), (0, 0, 0), 2)
    return im


@pytest.fixture(scope="module")
def arm_pair():
    fa, fb = analyse_frame(arm_image(0)), analyse_frame(arm_image(60, extra=True))
    return fa, fb, correspond(fa, fb)


def _turn(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Angle in degrees from q to p about the shoulder."""
    a = np.degrees(np.arctan2(*(p - PIVOT).T) - np.arctan2(*(q - PIVOT).T))
    return (a + 180.0) % 360.0 - 180.0


def _arm_vertices(plan, frame):
    """(radius at A, radius now, turn so far) about the shoulder of the arm's far vertices:
    those of matched strokes that turn by about 60 degrees from A to B."""
    out = []
    for k, tid in enumerate(frame.ids):
        tr = next(t for t in plan.tracks if t.id == tid)
        if tr.kind != "matched":
            continue
        r0 = np.hypot(*(tr.points_a - PIVOT).T)
        arm = (r0 > 40) & (np.abs(np.abs(_turn(tr.points_b, tr.points_a)) - 60.0) < 5.0)
        if arm.sum() > 5:
            turn = np.abs(_turn(frame.points[k][arm], tr.points_a[arm]))
            out.append((r0[arm], np.hypot(*(frame.points[k][arm] - PIVOT).T), turn))
    return out


def test_rotating_arm_travels_on_the_arc(arm_pair):
    fa, fb, corr = arm_pair
    plan = plan_inbetween(fa, fb, corr, interp="motion")
    far = _arm_vertices(plan, interpolate(plan, 0.5))
    assert far, "the arm's outline should be matched"
    for r0, rm, turn in far:
        assert np.abs(rm - r0).max() < 2.0  # stays on its circle about the shoulder
        assert np.abs(turn - 30.0).max() < 3.0  # and is halfway round
    lin = plan_inbetween(fa, fb, corr, interp="linear")
    shrink = max(np.abs(rm - r0).max() for r0, rm, _ in _arm_vertices(lin, interpolate(lin, 0.5)))
    assert shrink > 8.0  # a straight blend cuts across the arc


def test_keys_are_reproduced_exactly(arm_pair):
    fa, fb, corr = arm_pair
    plan = plan_inbetween(fa, fb, corr)
    for t, side in ((0.0, "points_a"), (1.0, "points_b")):
        frame = interpolate(plan, t)
        for k, tid in enumerate(frame.ids):
            tr = next(x for x in plan.tracks if x.id == tid)
            np.testing.assert_allclose(frame.points[k], getattr(tr, side))


def test_unmatched_stroke_fades_holds_or_hides(arm_pair):
    fa, fb, corr = arm_pair
    plan = plan_inbetween(fa, fb, corr)
    b_only = [t.id for t in plan.tracks if t.kind == "b_only"]
    assert b_only and plan.unmatched_b
    tid = b_only[0]

    def opacity(t, mode):
        f = interpolate(plan, t, unmatched=mode)
        return float(f.opacity[f.ids.index(tid)]) if tid in f.ids else 0.0

    assert opacity(0.25, "fade") == pytest.approx(0.25)
    assert opacity(0.75, "fade") == pytest.approx(0.75)
    assert opacity(0.25, "hold") == 0.0 and opacity(0.75, "hold") == 1.0
    assert opacity(0.75, "hide") == 0.0 and opacity(1.0, "hide") == 1.0
    assert opacity(0.0, "fade") == 0.0
    with pytest.raises(ValueError, match="unmatched: expected one of fade, hold, hide"):
        interpolate(plan, 0.5, unmatched="blink")
    with pytest.raises(ValueError, match="interp: expected one of"):
        plan_inbetween(fa, fb, corr, interp="cubic")


def test_interpolate_similarity_is_an_arc_about_the_fixed_point():
    pivot = np.array([10.0, 20.0])
    theta = np.radians(90)
    r = np.array([[np.cos(theta), -np.sin(theta)], [np.sin(theta), np.cos(theta)]])
    m = np.hstack([r, (pivot - r @ pivot)[:, None]])
    p = np.array([[10.0, 60.0]])
    for t in (0.25, 0.5, 0.75):
        q = apply(interpolate_similarity(m, t), p)[0]
        assert np.hypot(*(q - pivot)) == pytest.approx(40.0)
    np.testing.assert_allclose(apply(interpolate_similarity(m, 1.0), p), apply(m, p), atol=1e-9)


def test_align_pair_reverses_b_when_it_runs_the_other_way():
    a = np.column_stack([np.zeros(21), np.arange(21.0) * 3])
    b = a[::-1] + [2.0, 0.0]
    pa, _, pb, _ = align_pair(a, np.ones(21), a + [2.0, 0.0], b, np.ones(21), spacing=3.0)
    np.testing.assert_allclose(pb - pa, np.tile([2.0, 0.0], (len(pa), 1)), atol=1e-9)


def test_align_pair_lines_up_a_stroke_split_at_different_junctions():
    # the same line: A runs col 0..100, B only col 30..100 (B's junction is further on)
    a = np.column_stack([np.full(51, 5.0), np.linspace(0, 100, 51)])
    b = np.column_stack([np.full(36, 5.0), np.linspace(30, 100, 36)])
    pa, _, pb, _ = align_pair(a, np.ones(51), a, b, np.ones(36), spacing=2.0)
    common = pa[:, 1] >= 30
    np.testing.assert_allclose(pb[common], pa[common], atol=1e-9)  # overlap: identical vertices
    assert np.allclose(pb[~common, 1], 30.0)  # A's extra lead shrinks into B's end


def test_align_pair_rolls_closed_loops():
    ang = np.linspace(0, 2 * np.pi, 73)
    a = np.column_stack([50 + 20 * np.sin(ang), 50 + 20 * np.cos(ang)])
    b = np.roll(a[:-1], 25, axis=0)
    b = np.vstack([b, b[:1]])
    pa, _, pb, _ = align_pair(a, np.ones(73), a, b, np.ones(73), spacing=2.0)
    assert np.hypot(*(pa - pb).T).max() < 1.0


def test_frame_times_counts_spacing_and_eases():
    assert frame_times(count=3).tolist() == [0.25, 0.5, 0.75]
    assert frame_times(spacing=parse_spacing("0,0.1,0.3,0.7,0.9,1")).tolist() == [0.1, 0.3, 0.7, 0.9]
    assert frame_times(spacing=(0.5,)).tolist() == [0.5]
    ein = frame_times(count=3, ease_name="in")
    eout = frame_times(count=3, ease_name="out")
    assert ein[0] < 0.25 and eout[0] > 0.25 and np.all(np.diff(ein) > 0)
    np.testing.assert_allclose(frame_times(count=3, ease_name="in-out")[1], 0.5)
    assert exposure(3, on=2).tolist() == [0, 0, 1, 1, 2, 2]


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"count": 0}, "count: expected an int in 1..999"),
        ({"spacing": (0, 0.5, 0.4, 1)}, "spacing: expected strictly increasing"),
        ({"spacing": (0, 1.5)}, "spacing: expected values in \\[0, 1\\]"),
        ({"spacing": (0, 1)}, "spacing: expected at least one time strictly between 0 and 1"),
        ({"spacing": (0.5,), "count": 2}, "count: expected no count"),
        ({"spacing": (0.5,), "ease_name": "in"}, "ease: expected 'none' with a spacing list"),
        ({"count": 2, "ease_name": "fast"}, "ease: expected one of none, in, out, in-out"),
    ],
)
def test_frame_times_rejects_bad_timing(kwargs, message):
    with pytest.raises(ValueError, match=message):
        frame_times(**kwargs)


def test_parse_spacing_names_the_option():
    with pytest.raises(ValueError, match="spacing: expected comma-separated numbers"):
        parse_spacing("0,a,1")


def test_render_widths_and_determinism():
    pts = np.array([[20.0, 10.0], [20.0, 70.0]])
    frames = []
    for w in (1.0, 3.0, 5.0):
        f = StrokeFrame(0.5, (40, 80), ("s1",), (pts,), (np.full(2, w),), np.zeros((1, 3), np.uint8), np.ones(1))
        im = render_frame(f)
        ink = (255.0 - im[:, 40, 0]).sum() / 255.0
        assert ink == pytest.approx(w, abs=0.05)
        frames.append(im)
    again = render_frame(
        StrokeFrame(0.5, (40, 80), ("s1",), (pts,), (np.full(2, 5.0),), np.zeros((1, 3), np.uint8), np.ones(1))
    )
    assert again.tobytes() == frames[-1].tobytes()
    half = render_frame(
        StrokeFrame(0.5, (40, 80), ("s1",), (pts,), (np.full(2, 5.0),), np.zeros((1, 3), np.uint8), np.full(1, 0.5))
    )
    assert 120 <= int(half[20, 40, 0]) <= 135  # half opacity: mid grey


def test_warp_frame_moves_the_keys_pixels(arm_pair):
    from nakawari.inbetween import warp_frame

    fa, fb, corr = arm_pair
    plan = plan_inbetween(fa, fb, corr)
    a, b = fa.image, fb.image
    at0 = warp_frame(plan, 0.0, a, b)
    assert np.mean(np.abs(at0.astype(int) - a) > 8) < 0.005  # key A, pixel for pixel
    mid = warp_frame(plan, 0.5, a, b)
    assert mid.tobytes() == warp_frame(plan, 0.5, a, b).tobytes()
    ink = mid.min(axis=2) < 128
    tip = PIVOT + 95 * np.array([np.sin(np.radians(30)), np.cos(np.radians(30))])  # arm tip, halfway round
    r, c = np.rint(tip).astype(int)
    assert ink[r - 12 : r + 13, c - 12 : c + 13].any()
    with pytest.raises(ValueError, match="unmatched: expected one of"):
        warp_frame(plan, 0.5, a, b, unmatched="blink")


# --- the optical flow on the tracks, the warp renderer as default ---------------------------

LINE = np.array([[140.0, 20.0], [120.0, 60.0]])  # a floating open line (row, col)


def shifted_figure(dr: int, dc: int) -> np.ndarray:
    from drawings import figure

    im = figure(dr, dc, h=180)
    a, b = np.rint((LINE + [dr, dc])[:, ::-1]).astype(int)  # (x, y) at the cv call
    cv2.line(im, tuple(a.tolist()), tuple(b.tolist()), (0, 0, 0), 2)
    return im


def _segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    ab = b - a
    u = np.clip(((p - a) @ ab) / (ab @ ab), 0.0, 1.0)
    return np.hypot(*(a + u[:, None] * ab - p).T)


@pytest.fixture(scope="module")
def shift_pair():
    """A drawing and the same moved by (8, 4) px (too far for the leftovers' proximity pairing):
    the true middle is moved by (4, 2)."""
    fa, fb = analyse_frame(shifted_figure(0, 0)), analyse_frame(shifted_figure(8, 4))
    return fa, fb, correspond(fa, fb)


def test_unmatched_strokes_follow_the_flow_instead_of_fading(shift_pair):
    from nakawari.pipeline import Correspondence
    from nakawari.strokes import StrokeMatching

    fa, fb, corr = shift_pair
    # no stroke correspondence at all: every stroke of both keys is unmatched
    none = Correspondence(corr.matching, StrokeMatching(np.zeros((0, 2), np.int64), np.zeros(0)), corr.constraints)
    a, b = LINE + [4.0, 2.0]
    for flow in (True, False):
        plan = plan_inbetween(fa, fb, none, flow=flow)
        frame = interpolate(plan, 0.5)
        near = [k for k in range(len(frame.ids)) if np.median(_segment_distance(frame.points[k], a, b)) < 6]
        assert near
        for k in near:  # the areas' outlines are paired again by proximity; this line is not
            assert next(t for t in plan.tracks if t.id == frame.ids[k]).kind != "matched"
            off = _segment_distance(frame.points[k], a, b).max()
            if flow:  # halfway along the flow, and drawn in full: the line is in both keys
                assert off < 0.75 and frame.opacity[k] > 0.9
            else:  # without the flow, an unmatched line stays on its own key and fades
                assert off > 1.5 and frame.opacity[k] == pytest.approx(0.5)


def test_flow_residual_keeps_matched_strokes_halfway(shift_pair):
    fa, fb, corr = shift_pair
    plan = plan_inbetween(fa, fb, corr)
    frame = interpolate(plan, 0.5)
    for k, tid in enumerate(frame.ids):
        tr = next(t for t in plan.tracks if t.id == tid)
        if tr.kind == "matched":
            assert tr.flow is not None and tr.flow.mean() > 0.9  # the flow is consistent everywhere
            # a translation of (8, 4): halfway is (4, 2), up to a slide along the line itself
            d = frame.points[k] - tr.points_a
            assert np.abs(np.median(d, axis=0) - [4.0, 2.0]).max() < 1.0


def test_a_stroke_only_in_one_key_does_not_take_the_flow_of_blank_paper(arm_pair):
    fa, fb, corr = arm_pair
    plan = plan_inbetween(fa, fb, corr)
    box = [t for t in plan.tracks if t.kind == "b_only" and t.points_b[:, 0].min() > 115]
    assert box
    for tr in box:  # blank paper in A: the flow is zero both ways, but finds no line there
        assert tr.found is None or tr.found.max() < 0.1


def test_warp_is_the_default_renderer_and_uses_the_plans_keys(shift_pair):
    from nakawari.inbetween import DEFAULT_RENDER, RENDERS, inbetween_frames, warp_frame

    fa, fb, corr = shift_pair
    plan = plan_inbetween(fa, fb, corr)
    assert DEFAULT_RENDER == "warp" and DEFAULT_RENDER in RENDERS
    (frame, image), = inbetween_frames(plan, [0.5])
    assert image.tobytes() == warp_frame(plan, 0.5, fa.image, fb.image).tobytes() == warp_frame(plan, 0.5).tobytes()
    truth = shifted_figure(4, 2).min(axis=2) < 160
    got = image.min(axis=2) < 160
    off = cv2.distanceTransform((~truth).astype(np.uint8), cv2.DIST_L2, 3)[got]
    missed = cv2.distanceTransform((~got).astype(np.uint8), cv2.DIST_L2, 3)[truth]
    assert off.mean() < 0.2 and missed.mean() < 0.2  # the true middle, to a fraction of a px
    from dataclasses import replace

    with pytest.raises(ValueError, match="keys: expected the two key images"):
        inbetween_frames(replace(plan, keys=None), [0.5])


def test_loose_ink_moves_along_the_flow():
    from nakawari.inbetween._flow import key_flows, loose_ink

    a, b = np.full((40, 60, 3), 255, np.uint8), np.full((40, 60, 3), 255, np.uint8)
    cv2.circle(a, (20, 20), 6, (120, 120, 120), -1)  # a grey blob no stroke carries
    cv2.circle(b, (23, 22), 6, (120, 120, 120), -1)  # moved by (2, 3) (row, col)
    f_ab, f_ba = key_flows(a, b)
    marks = loose_ink(a, (), f_ab, f_ba)
    inner = np.hypot(*(marks.points - [20.0, 20.0]).T) < 3
    assert len(marks.points) > 50 and marks.ink.max() == pytest.approx(135.0)
    np.testing.assert_allclose(np.median(marks.shift[inner], axis=0), [2.0, 3.0], atol=0.5)
    with pytest.raises(ValueError, match="image_b: expected the shape of image_a"):
        key_flows(a, b[:30])


def test_a_symmetric_area_turns_with_its_neighbour():
    # a long limb (rectangle) with a circular button near its tip turns 50 degrees about the
    # shoulder: the button, a circle, fits any rotation; it must take the limb's
    def limb(angle: float) -> np.ndarray:
        im = np.full((220, 220, 3), 255, np.uint8)
        th = np.radians(angle)
        d, n = np.array([np.sin(th), np.cos(th)]), np.array([np.cos(th), -np.sin(th)])
        base = np.array([40.0, 40.0])
        poly = np.array([base + 14 * n, base + 150 * d + 14 * n, base + 150 * d - 14 * n, base - 14 * n])
        cv2.polylines(im, [np.rint(poly[:, ::-1]).astype(np.int32)], True, (0, 0, 0), 2)  # (x, y)
        centre = np.rint((base + 110 * d)[::-1]).astype(int)
        cv2.circle(im, tuple(centre.tolist()), 7, (0, 0, 0), 2)
        return im

    fa, fb = analyse_frame(limb(10)), analyse_frame(limb(60))
    plan = plan_inbetween(fa, fb, correspond(fa, fb), flow=False)
    m = plan.motions
    turns = np.degrees(np.arctan2(m.matrices[:, 1, 0], m.matrices[:, 0, 0]))
    size = fa.labeling.areas[m.areas - 1]
    button = int(np.argmin(size))
    assert size[button] < 200
    assert turns.max() - turns.min() < 10  # limb and button turn alike
    assert abs(abs(turns[button]) - 50) < 10
