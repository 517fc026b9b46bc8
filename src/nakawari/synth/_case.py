"""Assembly of a character keyframe pair: poses, degradations, rendering, ground truth."""

from __future__ import annotations

import numpy as np

from . import _character as ch
from . import _geometry as g
from . import _render as r
from ._types import KINDS, SynthCase, frozen

__all__ = ["MIN_AREA", "character_case", "render_frame", "stream"]

#: Closed areas (4-connected non-line pixels) smaller than this are filled with ink.
MIN_AREA = 10

_SUPERSAMPLE = 2
_WIDTH_RANGE = (0.55, 1.7)
# rng stream numbers (independent: adding a degradation never changes the poses)
_STYLE, _POSE, _SHADE, _CROP, _WIDTH, _GAPS, _SCAN, _JPEG = range(8)


def stream(seed: int, kind: str, which: int) -> np.random.Generator:
    """Independent generator for one aspect of a case."""
    code = (*KINDS, "many").index(kind)
    return np.random.default_rng([seed, code, which])


def render_frame(
    labels_ss: np.ndarray,
    labels: np.ndarray,
    factor: int,
    width: float,
    parent_of: np.ndarray,
    colour_of: np.ndarray,
    *,
    width_mult: np.ndarray | None,
    gaps: tuple[np.random.Generator, float] | None,
    scan: np.random.Generator | None,
    jpeg_quality: int | None,
) -> tuple[np.ndarray, np.ndarray]:
    """RGB image and parts map of one frame from its label maps."""
    inks = r.draw_inks(labels_ss, labels, factor, width, parent_of, colour_of, width_mult=width_mult)
    r.fill_fragments(inks, min_area=MIN_AREA)
    if gaps is not None:
        rng, rate = gaps
        n_bnd = int(np.count_nonzero(labels[:, :-1] != labels[:, 1:]))
        n_bnd += int(np.count_nonzero(labels[:-1, :] != labels[1:, :]))
        count = max(1, int(round(n_bnd * rate)))
        r.cut_gaps(inks, labels, rng, width=width, count=count)
    line = r.line_mask(inks)
    parts = np.where(line, 0, labels).astype(np.int32)
    rgb = r.compose(inks)
    if scan is not None:
        rgb = r.add_scan(rgb, scan)
    if jpeg_quality is not None:
        rgb = r.jpeg(rgb, jpeg_quality)
    return rgb, parts


def _camera(zoom: float, dr: float, dc: float, size: tuple[int, int]) -> np.ndarray:
    m = g.rotation_about((size[0] / 2.0, size[1] / 2.0), 0.0, zoom)
    m[:, 2] += (dr, dc)
    return m


def _items(
    char: ch.Character,
    pose: ch.Pose,
    camera: np.ndarray,
    order: tuple[str, ...],
    ids: dict[str, int],
    shades_of: dict[str, list[str]],
) -> list[r.Item]:
    mats = ch.bone_matrices(pose, char.unit)
    items: list[r.Item] = []
    for name in order:
        if name == "background":
            continue
        bone, poly = char.shapes[name]
        m = g.compose(camera, mats[bone])
        img = g.apply(m, poly)
        items.append(r.Item(ids[name], img))
        for sname in shades_of.get(name, ()):
            _, lit, inside = char.shade[sname]
            items.append(r.Item(ids[sname], g.apply(m, lit), clip=img, inside=inside))
    return items


def character_case(
    kind: str,
    seed: int,
    size: tuple[int, int],
    degradations: tuple[str, ...],
    line_width: float | None,
) -> SynthCase:
    """See :func:`nakawari.synth.generate_case` (arguments already validated)."""
    h, w = size
    width = float(line_width) if line_width is not None else max(1.5, 3.0 * min(h, w * 0.75) / 720.0)
    unit = 0.8 * min(h, 1.25 * w) / 1.1
    char = ch.build_character(stream(seed, kind, _STYLE), unit)
    pose_a, pose_b, behind_a, behind_b = ch.sample_pose_pair(kind, stream(seed, kind, _POSE), char, size)
    pose_m = ch.interpolate_pose(pose_a, pose_b, 0.5)

    # --- part ids: the base parts, then the selected shade parts
    names = ["line", *ch.BASE_PART_NAMES]
    shades: list[str] = []
    if "shade" in degradations:
        rng = stream(seed, kind, _SHADE)
        pick = rng.random(len(ch.SHADE_CANDIDATES)) < 0.65
        if pick.sum() < 6:
            pick[rng.choice(len(pick), size=6, replace=False)] = True
        shades = [s for s, p in zip(ch.SHADE_CANDIDATES, pick, strict=True) if p]
    names += shades
    ids = {n: i for i, n in enumerate(names)}
    shades_of: dict[str, list[str]] = {}
    parent_of = np.zeros(len(names), dtype=np.int64)
    colour_of = np.zeros(len(names), dtype=np.int64)
    for s in shades:
        parent = char.shade[s][0]
        shades_of.setdefault(parent, []).append(s)
        parent_of[ids[s]] = ids[parent]
        colour_of[ids[s]] = 2 if s.endswith(".highlight") else 1

    # --- camera (the "crop" degradation reframes A and B differently)
    cam_a = cam_b = (1.0, 0.0, 0.0)
    if "crop" in degradations:
        rng = stream(seed, kind, _CROP)
        if rng.random() < 0.5:
            cam_a = (rng.uniform(1.0, 1.05), rng.uniform(-0.03, 0.03) * h, rng.uniform(-0.03, 0.03) * w)
        sign = 1.0 if rng.random() < 0.5 else -1.0
        cam_b = (rng.uniform(1.05, 1.2), sign * rng.uniform(0.06, 0.12) * h, rng.uniform(-0.06, 0.06) * w)
    cam_m = tuple((x + y) / 2.0 for x, y in zip(cam_a, cam_b, strict=True))
    cams = {"a": _camera(*cam_a, size), "b": _camera(*cam_b, size), "m": _camera(*cam_m, size)}

    order_a = ch.depth_order(behind_a)
    order_b = ch.depth_order(behind_b)
    frames = {"a": (pose_a, order_a), "b": (pose_b, order_b), "m": (pose_m, order_a)}
    wrng = stream(seed, kind, _WIDTH) if "width" in degradations else None
    grng = stream(seed, kind, _GAPS) if "gaps" in degradations else None
    srng = stream(seed, kind, _SCAN) if "scan" in degradations else None
    jrng = stream(seed, kind, _JPEG) if "jpeg" in degradations else None
    out: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    for key in ("a", "b", "m"):
        pose, order = frames[key]
        items = _items(char, pose, cams[key], order, ids, shades_of)
        lab_ss = r.paint(items, size, _SUPERSAMPLE)
        lab = r.paint(items, size, 1)
        wm = r.width_field(wrng, size, lo=_WIDTH_RANGE[0], hi=_WIDTH_RANGE[1]) if wrng else None
        degraded = key != "m"  # the middle is the clean target: no gaps, scan or jpeg
        out[key] = render_frame(
            lab_ss, lab, _SUPERSAMPLE, width, parent_of, colour_of,
            width_mult=wm,
            gaps=(grng, grng.uniform(0.002, 0.004)) if grng is not None and degraded else None,
            scan=srng if degraded else None,
            jpeg_quality=int(jrng.integers(55, 86)) if jrng is not None and degraded else None,
        )  # fmt: skip

    # --- ground truth
    gap = width * (_WIDTH_RANGE[1] if "width" in degradations else 1.0) + 2.0
    pairs = r.stroke_pairs(out["a"][1], max_gap=gap) & r.stroke_pairs(out["b"][1], max_gap=gap)
    mats_a = ch.bone_matrices(pose_a, unit)
    mats_b = ch.bone_matrices(pose_b, unit)
    transforms: dict[int, np.ndarray] = {ids["background"]: frozen(np.eye(2, 3))}
    for name in names[2:]:
        bone = char.shapes[char.shade[name][0] if name in char.shade else name][0]
        ma = g.compose(cams["a"], mats_a[bone])
        mb = g.compose(cams["b"], mats_b[bone])
        transforms[ids[name]] = frozen(g.compose(mb, g.invert(ma)))

    def id_order(order: tuple[str, ...]) -> tuple[int, ...]:
        return tuple(i for n in order for i in (ids[n], *(ids[s] for s in shades_of.get(n, ()))))

    return SynthCase(
        a=frozen(out["a"][0]),
        b=frozen(out["b"][0]),
        middle=frozen(out["m"][0]),
        parts_a=frozen(out["a"][1]),
        parts_b=frozen(out["b"][1]),
        parts_middle=frozen(out["m"][1]),
        part_names=tuple(names),
        stroke_truth=tuple(sorted(pairs)),
        transforms_ab=transforms,
        depth_order_a=id_order(order_a),
        depth_order_b=id_order(order_b),
        kind=kind,
        seed=seed,
        degradations=degradations,
        size=size,
        line_width=width,
        stroke_gap=gap,
    )
