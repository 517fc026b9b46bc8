"""Stroke tracks from A to B and their position at any time t.

A *track* is one stroke's journey: a matched stroke pair with corresponding vertices, or
an unmatched stroke of one key. Tracks are built once (:func:`plan_inbetween`) and
evaluated at any t (:func:`interpolate`).

``"linear"`` blends the vertex positions directly: ``x(t) = (1 - t) x_A + t x_B``.

``"motion"`` (the default) moves each stroke with the areas it bounds. Stroke A is mapped
into B by each of its (matched, non-background) areas' motions; the area whose motion
carries it closer to stroke B gets the larger weight, ``w_k ~ exp(-d_k / sigma)`` with
``d_k`` the mean distance to stroke B and ``sigma`` half the line width, so an outline
drawn over another area follows the area it belongs to. Then

    ``x(t) = sum_k w_k M_k(t) x_A  +  t * (x_B - sum_k w_k M_k(1) x_A)``

where ``M_k(t)`` is the area's motion interpolated on arcs (see ``_motion``) and the
second term is the residual deformation, blended linearly.

The residual also listens to the keys' own pixels (``_flow``): the optical flow between the
keys, both ways, says where each vertex's line is in the other key wherever the flow is
consistent (a vertex carried forward and back lands where it started). There the vertex's
other end is the flow's, and it travels in a straight line: small motion then reaches flow
precision, a stroke paired with the wrong partner or split differently by the tracer goes
where its line really goes, while large articulated motion, where the flow is lost, is
still carried by the areas' motion on arcs. A vertex's :attr:`Track.flow` says how much the
flow decided it. At t = 0 and t = 1 the tracks are at ``points_a`` and ``points_b``.
Line widths and colours are blended linearly in both modes.

An unmatched stroke of A moves with its areas (motion mode), or along the flow where it is
consistent, and fades out, holds until the middle, or hides; one of B is moved back from B
by the inverse motion (or the flow) and fades in -- except where the flow found its line in
the other key (:attr:`Track.found`: the tracer or the correspondence missed the pair, the
line is in both keys), where it stays drawn.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import cv2
import numpy as np
from scipy.spatial import cKDTree

from ._flow import LooseInk, flow_ends, ink_ratio, key_flows, loose_ink, trust
from ._motion import AreaMotions, _inverse, apply, estimate_motions, fit_similarity
from ._vertex import align_pair, arc_lengths, resample

__all__ = [
    "INTERPS",
    "Inbetweening",
    "StrokeFrame",
    "Track",
    "UNMATCHED",
    "interpolate",
    "opacity",
    "plan_inbetween",
    "track_positions",
    "vertex_opacity",
]

#: Interpolation modes; the first is the default.
INTERPS: tuple[str, ...] = ("motion", "linear")
#: What unmatched strokes do in the inbetweens.
UNMATCHED: tuple[str, ...] = ("fade", "hold", "hide")
#: Forward-backward flow error (px) up to which a vertex follows the flow, and from which it
#: does not at all.
_FLOW_GOOD, _FLOW_BAD = 3.0, 8.0
_FLOW_GOOD_LOOSE, _FLOW_BAD_LOOSE = 10.0, 25.0
_OUTLIER = 2.0
#: A stroke whose sure share (at least this) of vertices the flow takes more than
#: ``_FILL_FAR`` outlier distances from the track's ends: the rest follows the flow's similarity.
_FILL_SHARE = 0.5
_FILL_FAR = 2.0


@dataclass(frozen=True)
class Track:
    """One stroke from key A to key B.

    Attributes
    ----------
    id : str
        ``"s<id>"`` for a track with a stroke of A (A's stroke id), ``"b<id>"`` for a
        stroke of B alone. The same in every exported frame.
    stroke_a, stroke_b : int
        Stroke ids in A and B, 0 for none.
    points_a, points_b : (K, 2) float64
        Corresponding vertices (row, col) at t = 0 and t = 1. For an unmatched stroke the
        missing side is where its areas' motion takes it (or the same points, in linear).
    widths_a, widths_b : (K,) float64
        Line widths in px.
    colour_a, colour_b : (3,) float64
        Line colour (RGB) in each key.
    motion : (2,) int64
        Indices into :attr:`Inbetweening.motions` of the areas it follows, -1 for none.
    weights : (2,) float64
        Their weights (summing to 1 where any motion is used).
    source : str
        ``"correspondence"`` for a pair of the stroke correspondence, ``"proximity"`` for
        two leftover strokes paired here because A's, moved by its areas, lies on B's.
    flow : (K,) float64 or None
        Per vertex, how much the keys' optical flow decided its other end (1) rather than
        the stroke correspondence and the areas' motion (0); see :func:`plan_inbetween`.
        Where it is 1 the vertex travels in a straight line instead of on its areas' arc.
        None: 0 everywhere.
    found : (K,) float64 or None
        For an unmatched stroke, per vertex, how surely the flow found its line in the other
        key; there it does not fade (nor hold or hide): it is in both keys, only the tracer
        or the correspondence missed it. None: 0 everywhere.
    """

    id: str
    stroke_a: int
    stroke_b: int
    points_a: np.ndarray
    points_b: np.ndarray
    widths_a: np.ndarray
    widths_b: np.ndarray
    colour_a: np.ndarray
    colour_b: np.ndarray
    motion: np.ndarray
    weights: np.ndarray
    source: str = "correspondence"
    flow: np.ndarray | None = None
    found: np.ndarray | None = None

    @property
    def kind(self) -> str:
        """``"matched"``, ``"a_only"`` or ``"b_only"``."""
        if self.stroke_a and self.stroke_b:
            return "matched"
        return "a_only" if self.stroke_a else "b_only"


@dataclass(frozen=True)
class Inbetweening:
    """Everything needed to draw the inbetweens of a key pair at any time."""

    shape: tuple[int, int]
    tracks: tuple[Track, ...]
    motions: AreaMotions
    interp: str
    #: (f_ab, f_ba): the keys' optical flow, (H, W, 2) float32 (row, col), or None.
    flows: tuple[np.ndarray, np.ndarray] | None = None
    #: (image_a, image_b): the keys (RGB uint8), for the warp renderer, or None.
    keys: tuple[np.ndarray, np.ndarray] | None = None
    #: (loose_a, loose_b): each key's ink no track carries (:class:`LooseInk`), or None.
    loose: tuple[LooseInk, LooseInk] | None = None

    @property
    def unmatched_a(self) -> tuple[int, ...]:
        """Stroke ids of A with no partner."""
        return tuple(t.stroke_a for t in self.tracks if t.kind == "a_only")

    @property
    def unmatched_b(self) -> tuple[int, ...]:
        """Stroke ids of B with no partner."""
        return tuple(t.stroke_b for t in self.tracks if t.kind == "b_only")


@dataclass(frozen=True)
class StrokeFrame:
    """The strokes of one frame: polylines with widths, colours and opacities.

    ``points[k]`` is (K, 2) (row, col); ``colours`` (n, 3) uint8 RGB; ``opacity`` (n,).
    """

    t: float
    shape: tuple[int, int]
    ids: tuple[str, ...]
    points: tuple[np.ndarray, ...]
    widths: tuple[np.ndarray, ...]
    colours: np.ndarray
    opacity: np.ndarray


def _stroke_colour(dark: np.ndarray, points: np.ndarray) -> np.ndarray:
    h, w = dark.shape[:2]
    r = np.clip(np.rint(points[:, 0]).astype(int), 0, h - 1)
    c = np.clip(np.rint(points[:, 1]).astype(int), 0, w - 1)
    return np.median(dark[r, c].astype(np.float64), axis=0)


def _darkest(image: np.ndarray) -> np.ndarray:
    """Per-channel 3x3 minimum: the ink colour next to each traced vertex."""
    return cv2.erode(np.ascontiguousarray(image), np.ones((3, 3), np.uint8))


def _smooth_widths(widths: np.ndarray) -> np.ndarray:
    """Running median (9 vertices) clipped to [0.6, 1.4] x the stroke's median: the traced
    widths swell where lines meet (the distance transform grows at junctions)."""
    w = np.asarray(widths, np.float64)
    if len(w) == 0:
        return w
    med = float(np.median(w))
    if len(w) >= 3:
        pad = np.pad(w, 4, mode="edge")
        w = np.median(np.lib.stride_tricks.sliding_window_view(pad, 9), axis=1)
    return np.clip(w, 0.6 * med, 1.4 * med)


def _chamfer(moved: np.ndarray, tree: cKDTree) -> float:
    return float(tree.query(moved, k=1)[0].mean())


def _check_interp(interp: str) -> str:
    if interp not in INTERPS:
        raise ValueError(f"interp: expected one of {', '.join(INTERPS)}, got {interp!r}")
    return interp


def plan_inbetween(
    fa, fb, correspondence, *, interp: str = "motion", spacing: float = 2.0, flow: bool = True
) -> Inbetweening:
    """Build the stroke tracks of a key pair.

    Parameters
    ----------
    fa, fb : nakawari.pipeline.Frame
        The analysed keys.
    correspondence : nakawari.pipeline.Correspondence
        Their area and stroke correspondence.
    interp : str
        One of :data:`INTERPS`.
    spacing : float
        Vertex spacing in px along the tracks.
    flow : bool
        In ``"motion"``, let the vertices follow the keys' optical flow where it is
        consistent both ways (see ``_flow``); False keeps the areas' motion alone.

    Returns
    -------
    Inbetweening
    """
    interp = _check_interp(interp)
    if not spacing > 0:
        raise ValueError(f"spacing: expected a positive number of px, got {spacing!r}")
    la, lb = fa.labeling, fb.labeling
    if la.labels.shape != lb.labels.shape:
        raise ValueError(f"frames: expected keys of the same size, got {la.labels.shape} and {lb.labels.shape}")
    lw = float(max(la.line_width, lb.line_width, 1.0))
    m = correspondence.matching
    a2b, b2a = m.a_to_b(), m.b_to_a()
    area_pairs = {int(a): int(a2b[a]) for a in range(1, m.n_a + 1) if a2b[a]}
    pairs = np.asarray(correspondence.strokes.pairs, np.int64).reshape(-1, 2)
    motions = estimate_motions(
        fa.strokes, fb.strokes, pairs, area_pairs,
        centroids_a=la.centroids, centroids_b=lb.centroids, areas_a=la.areas,
        adjacency_a=la.adjacency, background_a=la.background, tol=lw,
    )  # fmt: skip
    dark_a, dark_b = _darkest(fa.image), _darkest(fb.image)
    strokes_a = tuple(replace(s, widths=_smooth_widths(s.widths)) for s in fa.strokes)
    strokes_b = tuple(replace(s, widths=_smooth_widths(s.widths)) for s in fb.strokes)
    by_a = {s.id: s for s in strokes_a}
    by_b = {s.id: s for s in strokes_b}
    sigma = max(0.5 * lw, 0.75)
    none = np.array([-1, -1], np.int64)
    tracks: list[Track] = []

    def candidates(regions: tuple[int, int]) -> list[int]:
        out = []
        for r in dict.fromkeys(regions):
            k = motions.index(int(r)) if r != la.background else -1
            if k >= 0:
                out.append(k)
        return out

    def moved_by(ks: list[int], ws: np.ndarray, pts: np.ndarray) -> np.ndarray:
        if not ks:
            return pts.copy()
        return sum(w * apply(motions.matrices[k], pts) for k, w in zip(ks, ws))

    def pack(ks: list[int], ws: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        idx, wt = none.copy(), np.zeros(2)
        idx[: len(ks)] = ks
        wt[: len(ks)] = ws
        return idx, wt

    flows = greys = None
    if interp == "motion" and flow:
        flows = key_flows(fa.image, fb.image)
        greys = tuple(cv2.cvtColor(k.image, cv2.COLOR_RGB2GRAY).astype(np.float32) for k in (fa, fb))
        greys = greys + tuple(cv2.erode(g, np.ones((3, 3), np.uint8)) for g in greys)  # and their 3x3 minima
    for ka, kb in pairs.tolist():
        sa, sb = by_a[ka], by_b[kb]
        ks = candidates(sa.regions)
        ws = np.zeros(0)
        if ks:
            tree = cKDTree(sb.points)
            d = np.array([_chamfer(apply(motions.matrices[k], sa.points), tree) for k in ks])
            ws = np.exp(-(d - d.min()) / sigma)
            ws = ws / ws.sum()
        moved = moved_by(ks, ws, sa.points)
        pa, wa, pb, wb = align_pair(sa.points, sa.widths, moved, sb.points, sb.widths, spacing=spacing, tol=2.0 * lw + 2.0)
        idx, wt = pack(ks, ws)
        tracks.append(Track(
            id=f"s{ka}", stroke_a=ka, stroke_b=kb, points_a=pa, points_b=pb, widths_a=wa, widths_b=wb,
            colour_a=_stroke_colour(dark_a, sa.points), colour_b=_stroke_colour(dark_b, sb.points),
            motion=idx, weights=wt,
        ))  # fmt: skip
    matched_a, matched_b = set(pairs[:, 0].tolist()), set(pairs[:, 1].tolist())

    def front_first(ks: list[int], regions: tuple[int, int], depth) -> tuple[list[int], np.ndarray]:
        if len(ks) == 2:
            i, j = (int(motions.areas[k]) for k in ks)
            rel = depth.relation(i, j)
            if rel > 0:
                return ks[:1], np.ones(1)
            if rel < 0:
                return ks[1:], np.ones(1)
            return ks, np.full(2, 0.5)
        return ks, np.ones(len(ks))

    def resampled(s) -> tuple[np.ndarray, np.ndarray]:
        n = max(2, int(np.ceil(arc_lengths(s.points)[-1] / spacing)) + 1)
        pts = resample(s.points, n)
        cum = arc_lengths(s.points)
        wid = np.interp(arc_lengths(pts), cum, s.widths) if len(cum) > 1 else np.repeat(s.widths[:1], n)
        return pts, wid

    left_a = []  # (stroke, resampled points, widths, motions, weights, predicted points in B)
    for s in strokes_a:
        if s.id not in matched_a:
            ks, ws = front_first(candidates(s.regions), s.regions, fa.depth)
            pts, wid = resampled(s)
            left_a.append((s, pts, wid, ks, ws, moved_by(ks, ws, pts)))
    left_b = []  # (stroke, resampled points, widths, motion, weight)
    for s in strokes_b:
        if s.id not in matched_b:
            regions_a = tuple(int(b2a[r]) for r in s.regions)
            ks, ws = front_first(candidates(tuple(r for r in regions_a if r)), regions_a, fa.depth)
            pts, wid = resampled(s)
            left_b.append((s, pts, wid, ks[:1], np.ones(min(1, len(ks)))))  # one motion: exact inverse
    extra = _pair_leftovers([x[5] for x in left_a], [x[1] for x in left_b], tol=2.0 * lw + 2.0, min_len=4.0 * lw)
    paired_a = {i for i, _ in extra}
    paired_b = {j for _, j in extra}
    for i, j in extra:
        sa, _, _, ks, ws, _ = left_a[i]
        sb = left_b[j][0]
        pa, wa, pb, wb = align_pair(
            sa.points, sa.widths, moved_by(ks, ws, sa.points), sb.points, sb.widths, spacing=spacing, tol=2.0 * lw + 2.0
        )
        idx, wt = pack(ks, ws)
        tracks.append(Track(
            id=f"s{sa.id}", stroke_a=sa.id, stroke_b=sb.id, points_a=pa, points_b=pb, widths_a=wa, widths_b=wb,
            colour_a=_stroke_colour(dark_a, sa.points), colour_b=_stroke_colour(dark_b, sb.points),
            motion=idx, weights=wt, source="proximity",
        ))  # fmt: skip
    for i, (s, pts, wid, ks, ws, pred) in enumerate(left_a):
        if i in paired_a:
            continue
        col = _stroke_colour(dark_a, s.points)
        other = pred if interp == "motion" else pts.copy()
        idx, wt = pack(ks, ws)
        tracks.append(Track(f"s{s.id}", s.id, 0, pts, other, wid, wid.copy(), col, col.copy(), idx, wt))
    for j, (s, pts, wid, ks, ws) in enumerate(left_b):
        if j in paired_b:
            continue
        col = _stroke_colour(dark_b, s.points)
        back = apply(_inverse(motions.matrices[ks[0]]), pts) if (ks and interp == "motion") else pts.copy()
        idx, wt = pack(ks, ws)
        tracks.append(Track(f"b{s.id}", 0, s.id, back, pts, wid.copy(), wid, col.copy(), col, idx, wt))
    tracks.sort(key=lambda tr: (tr.stroke_a == 0, tr.stroke_a or tr.stroke_b))
    loose = None
    if flows is not None:
        tracks = _follow_flow(tracks, flows, greys, motions.matrices, lw=lw)
        loose = (loose_ink(fa.image, strokes_a, *flows), loose_ink(fb.image, strokes_b, *flows[::-1]))
    return Inbetweening(
        shape=tuple(int(v) for v in la.labels.shape), tracks=tuple(tracks), motions=motions, interp=interp,
        flows=flows, keys=(fa.image, fb.image), loose=loose,
    )  # fmt: skip


def _follow_flow(tracks: list[Track], flows, greys, matrices: np.ndarray, *, lw: float) -> list[Track]:
    """Tracks whose vertices follow the optical flow where it can be trusted.

    For a track with a stroke of A, each vertex's end in B becomes ``w e_flow + (1 - w) e``
    (``e`` the track's end, ``e_flow`` where the flow A -> B takes the vertex, ``w`` from
    :func:`trust` on the forward-backward error); a track of B alone moves its start in A
    the same way, with the flow B -> A. ``w`` is kept as :attr:`Track.flow`: where the flow
    is trusted the vertex travels in a straight line (the flow is only trusted where the
    keys differ little, and a straight line is what it says).

    The flow is trusted up to ``_FLOW_GOOD`` px of error and not from ``_FLOW_BAD`` px on;
    more loosely (``_FLOW_GOOD_LOOSE``, ``_FLOW_BAD_LOOSE``) for an unmatched stroke, which
    has no end but its areas' motion, and for a matched pair that its own areas' motion
    contradicts (B's vertices lie a median of more than ``_OUTLIER`` line widths + 2 px from
    where the motion takes A's: the correspondence paired two different lines). An unmatched
    stroke also records in :attr:`Track.found` where the flow found ink in the other key:
    there it does not fade. (Over blank paper the flow is zero both ways, consistent but
    meaningless for that question.)

    When the flow is sure (w > 0.5) on at least half of a stroke and takes it far from the
    track's ends there (the pair is wrong), the rest of the stroke, where the flow is lost,
    follows the similarity fitted to the sure part's flow (if it fits within half a line width
    + 1 px) rather than the track's wrong ends, and the whole stroke travels straight.
    """
    out = []
    far = _OUTLIER * lw + 2.0
    for tr in tracks:
        forward = bool(tr.stroke_a)
        src, other = (tr.points_a, tr.points_b) if forward else (tr.points_b, tr.points_a)
        fwd, bwd = flows if forward else flows[::-1]
        ends, err = flow_ends(src, fwd, bwd)
        good, bad = _FLOW_GOOD_LOOSE, _FLOW_BAD_LOOSE
        if tr.kind == "matched":
            rigid = tr.points_b
            if tr.motion[0] >= 0:
                pairs = [(k, w) for k, w in zip(tr.motion.tolist(), tr.weights.tolist()) if k >= 0 and w > 0]
                rigid = sum(w * apply(matrices[k], tr.points_a) for k, w in pairs)
            if float(np.median(np.hypot(*(rigid - tr.points_b).T))) <= far:
                good, bad = _FLOW_GOOD, _FLOW_BAD
        w = trust(err, good=good, bad=bad)
        found = None
        if tr.kind != "matched":
            own, oth = (greys[0], greys[3]) if forward else (greys[1], greys[2])
            found = trust(err, ink_ratio(own, oth, src, ends), good=good, bad=bad)
        if not w.any():
            out.append(tr)
            continue
        sure = w > 0.5
        w_path = w
        if len(src) >= 3 and _FILL_SHARE <= sure.mean() < 1.0 and np.median(np.hypot(*(ends[sure] - other[sure]).T)) > _FILL_FAR * far:
            # the flow contradicts the track where it is sure: the rest of the stroke, where the
            # flow is lost, follows the similarity the flow gives the sure part (if it fits)
            sim = fit_similarity(src[sure], ends[sure])
            if np.median(np.hypot(*(apply(sim, src[sure]) - ends[sure]).T)) <= 0.5 * lw + 1.0:
                other = apply(sim, src)
                w_path = np.ones_like(w)
        moved = w[:, None] * ends + (1.0 - w[:, None]) * other
        if forward:
            out.append(replace(tr, points_b=moved, flow=w_path, found=found))
        else:
            out.append(replace(tr, points_a=moved, flow=w_path, found=found))
    return out


def _pair_leftovers(pred_a: list[np.ndarray], pts_b: list[np.ndarray], *, tol: float, min_len: float) -> list[tuple[int, int]]:
    """Pair unmatched strokes of A (moved into B) with unmatched strokes of B that they lie on.

    The overlap of (i, j) is the larger of the share of i's vertices whose nearest leftover
    vertex of B within ``tol`` belongs to j, and the same from j's side; pairs overlapping by
    at least half (and ``min_len`` px) are taken greedily, best first, each stroke once.
    """
    if not pred_a or not pts_b:
        return []
    owner_b = np.concatenate([np.full(len(p), k) for k, p in enumerate(pts_b)])
    owner_a = np.concatenate([np.full(len(p), k) for k, p in enumerate(pred_a)])
    tree_b = cKDTree(np.vstack(pts_b))
    tree_a = cKDTree(np.vstack(pred_a))
    hits: dict[tuple[int, int], list[float]] = {}
    for pts, owner_self, tree, owner_other, side in (
        (np.vstack(pred_a), owner_a, tree_b, owner_b, 0),
        (np.vstack(pts_b), owner_b, tree_a, owner_a, 1),
    ):
        d, j = tree.query(pts, k=1, distance_upper_bound=tol)
        ok = np.isfinite(d)
        counts: dict[tuple[int, int], int] = {}
        for a, b in zip(owner_self[ok].tolist(), owner_other[j[ok]].tolist()):
            counts[(a, b)] = counts.get((a, b), 0) + 1
        sizes = np.bincount(owner_self)
        for (a, b), n in counts.items():
            key = (a, b) if side == 0 else (b, a)
            hits.setdefault(key, [0.0, 0.0])[side] = n / sizes[a]
    spacing = np.array([np.hypot(*np.diff(p, axis=0).T).mean() if len(p) > 1 else 0.0 for p in pred_a])
    scored = []
    for (i, j), (fa_, fb_) in hits.items():
        share = max(fa_, fb_)
        if share >= 0.5 and fa_ * len(pred_a[i]) * spacing[i] >= min_len:
            scored.append((-share, i, j))
    scored.sort()
    used_a, used_b, out = set(), set(), []
    for _, i, j in scored:
        if i not in used_a and j not in used_b:
            used_a.add(i)
            used_b.add(j)
            out.append((i, j))
    return sorted(out)


def opacity(kind: str, t: float, unmatched: str) -> float:
    """Opacity of a track of ``kind`` (see :attr:`Track.kind`) at time ``t``."""
    if kind == "matched":
        return 1.0
    u = t if kind == "a_only" else 1.0 - t  # 0 at the stroke's own key
    if u <= 0.0:
        return 1.0
    if u >= 1.0:
        return 0.0
    if unmatched == "fade":
        return 1.0 - u
    if unmatched == "hold":
        return 1.0 if u < 0.5 else 0.0
    return 0.0


def vertex_opacity(track: Track, t: float, unmatched: str) -> np.ndarray:
    """(K,) opacity of each vertex of ``track`` at time ``t``: :func:`opacity`, raised to 1
    where the optical flow found the line of an unmatched stroke in the other key."""
    op = opacity(track.kind, t, unmatched)
    n = len(track.points_a)
    if track.found is None or track.kind == "matched" or not 0.0 < t < 1.0:
        return np.full(n, op)
    return track.found + (1.0 - track.found) * op


def track_positions(plan: Inbetweening, t: float) -> tuple[np.ndarray, ...]:
    """(K, 2) vertex positions (row, col) of every track at time ``t``, in track order."""
    mt = plan.motions.at(t) if plan.interp == "motion" and len(plan.motions.areas) and 0.0 < t < 1.0 else None
    m1 = plan.motions.matrices
    out = []
    for tr in plan.tracks:
        if t == 0.0:
            x = tr.points_a.copy()
        elif t == 1.0:
            x = tr.points_b.copy()
        elif mt is None or tr.motion[0] < 0:
            x = (1.0 - t) * tr.points_a + t * tr.points_b
        else:
            xa = tr.points_a
            now = np.zeros_like(xa)
            end = np.zeros_like(xa)
            for k, w in zip(tr.motion.tolist(), tr.weights.tolist()):
                if k >= 0 and w > 0:
                    now += w * apply(mt[k], xa)
                    end += w * apply(m1[k], xa)
            x = now + t * (tr.points_b - end)
            if tr.flow is not None:
                f = tr.flow[:, None]
                x = (1.0 - f) * x + f * ((1.0 - t) * xa + t * tr.points_b)
        out.append(x)
    return tuple(out)


def interpolate(plan: Inbetweening, t: float, *, unmatched: str = "fade") -> StrokeFrame:
    """The strokes at time ``t`` in [0, 1] (0 = key A, 1 = key B).

    Parameters
    ----------
    plan : Inbetweening
        From :func:`plan_inbetween`.
    t : float
        Time.
    unmatched : str
        One of :data:`UNMATCHED`: ``"fade"`` (an unmatched stroke of A fades out as t
        grows, one of B fades in), ``"hold"`` (A's are kept whole until t = 0.5, B's
        from t = 0.5 on) or ``"hide"`` (drawn in their own key only).

    Returns
    -------
    StrokeFrame
        Strokes with zero opacity are left out.
    """
    if unmatched not in UNMATCHED:
        raise ValueError(f"unmatched: expected one of {', '.join(UNMATCHED)}, got {unmatched!r}")
    t = float(t)
    if not 0.0 <= t <= 1.0:
        raise ValueError(f"t: expected a time in [0, 1], got {t!r}")
    ids, pts_out, wid_out, cols, ops = [], [], [], [], []
    for tr, x in zip(plan.tracks, track_positions(plan, t)):
        op = float(vertex_opacity(tr, t, unmatched).mean()) if len(x) else opacity(tr.kind, t, unmatched)
        if op <= 0.0:
            continue
        ids.append(tr.id)
        pts_out.append(x)
        wid_out.append((1.0 - t) * tr.widths_a + t * tr.widths_b)
        cols.append((1.0 - t) * tr.colour_a + t * tr.colour_b)
        ops.append(op)
    return StrokeFrame(
        t=t,
        shape=plan.shape,
        ids=tuple(ids),
        points=tuple(pts_out),
        widths=tuple(wid_out),
        colours=np.clip(np.rint(np.array(cols, np.float64).reshape(-1, 3)), 0, 255).astype(np.uint8),
        opacity=np.array(ops, np.float64),
    )
