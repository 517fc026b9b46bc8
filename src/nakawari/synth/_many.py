"""A keyframe pair with many closed areas (Voronoi cells), for scaling benchmarks.

Seeds on a jittered grid define Voronoi cells inside a rounded "sheet" (a
superellipse covering most of the frame); outside the sheet is the background.
Frame B shows the same sheet moved by a similarity (shift, slight rotation and
scale) and a smooth warp of a fraction of a cell. Every frame is computed by mapping
each pixel back into the coordinates of A, so the part maps are exact.
"""

from __future__ import annotations

import math

import numpy as np

from . import _geometry as g
from . import _render as r
from ._case import render_frame, stream
from ._types import SynthCase, frozen

__all__ = ["cell_spacing", "many_case"]

_JITTER = 0.3  # seed jitter in cells; <= 0.3 keeps the 3x3 nearest-seed search exact
_POWER = 4.0  # superellipse exponent of the sheet


def _sheet_axes(size: tuple[int, int]) -> tuple[float, float]:
    return 0.44 * size[0], 0.44 * size[1]


def cell_spacing(size: tuple[int, int], n_areas: int) -> float:
    """Grid spacing so that the sheet holds about ``n_areas - 1`` (partial) cells."""
    a, b = _sheet_axes(size)
    area = 4.0 * a * b * math.gamma(1 + 1 / _POWER) ** 2 / math.gamma(1 + 2 / _POWER)
    perim = 2.0 * math.pi * math.sqrt((a * a + b * b) / 2.0) * 1.05
    # area / s^2 + perim / (2 s) = n - 1, solved for 1 / s
    n = max(n_areas - 1, 1)
    x = (-perim / 2.0 + math.sqrt(perim * perim / 4.0 + 4.0 * area * n)) / (2.0 * area)
    return 1.0 / x


class _Cells:
    def __init__(self, rng: np.random.Generator, size: tuple[int, int], spacing: float) -> None:
        h, w = size
        self.size = size
        self.s = spacing
        self.axes = _sheet_axes(size)
        pad = 3.0 * spacing + 0.1 * max(h, w)
        self.origin = np.array([-pad, -pad])
        self.rows = int(math.ceil((h + 2 * pad) / spacing))
        self.cols = int(math.ceil((w + 2 * pad) / spacing))
        jit = rng.uniform(-_JITTER, _JITTER, size=(self.rows, self.cols, 2))
        ii, jj = np.mgrid[0 : self.rows, 0 : self.cols]
        self.seeds = (np.stack([ii, jj], axis=-1) + 0.5 + jit) * spacing + self.origin

    def labels(self, pr: np.ndarray, pc: np.ndarray) -> np.ndarray:
        """Raw cell ids (2 + row * cols + col; 1 outside the sheet) at A coordinates."""
        h, w = self.size
        a, b = self.axes
        out = np.empty(pr.shape, dtype=np.int64)
        sr = self.seeds[..., 0].ravel()
        sc = self.seeds[..., 1].ravel()
        step = 64
        for r0 in range(0, pr.shape[0], step):
            yr, yc = pr[r0 : r0 + step], pc[r0 : r0 + step]
            inside = (np.abs((yr - h / 2.0) / a) ** _POWER + np.abs((yc - w / 2.0) / b) ** _POWER) <= 1.0
            gi = np.floor((yr - self.origin[0]) / self.s).astype(np.int64)
            gj = np.floor((yc - self.origin[1]) / self.s).astype(np.int64)
            best = np.full(yr.shape, np.inf)
            lab = np.zeros(yr.shape, dtype=np.int64)
            better = np.empty(yr.shape, dtype=bool)
            for di in (-1, 0, 1):
                ci = np.clip(gi + di, 0, self.rows - 1) * self.cols
                for dj in (-1, 0, 1):
                    flat = ci + np.clip(gj + dj, 0, self.cols - 1)
                    d = (yr - sr[flat]) ** 2
                    d += (yc - sc[flat]) ** 2
                    np.less(d, best, out=better)
                    np.copyto(best, d, where=better)
                    np.copyto(lab, flat, where=better)
            out[r0 : r0 + step] = np.where(inside, lab + 2, 1)
        return out


def many_case(n_areas: int, seed: int, size: tuple[int, int], line_width: float) -> SynthCase:
    """See :func:`nakawari.synth.generate_many_areas` (arguments already validated)."""
    h, w = size
    rng = stream(seed, "many", 0)
    spacing = cell_spacing(size, n_areas)
    cells = _Cells(rng, size, spacing)
    # motion A -> B: similarity about the centre plus a smooth warp (backward map)
    theta = math.radians(rng.uniform(1.0, 3.0) * (1 if rng.random() < 0.5 else -1))
    zoom = rng.uniform(0.98, 1.02)
    shift = rng.uniform(0.01, 0.03, size=2) * np.array([h, w]) * np.where(rng.random(2) < 0.5, 1, -1)
    amp = 0.12 * spacing
    k = rng.uniform(1.0, 2.5, size=(2, 2)) * 2.0 * math.pi / np.array([h, w])
    phase = rng.uniform(0.0, 2.0 * math.pi, size=2)
    centre = (h / 2.0, w / 2.0)

    def similarity(t: float) -> np.ndarray:
        m = g.rotation_about(centre, t * theta, 1.0 + t * (zoom - 1.0))
        m[:, 2] += t * shift
        return m

    yy, xx = np.mgrid[0:h, 0:w].astype(np.float64)

    def frame_labels(t: float) -> np.ndarray:
        inv = g.invert(similarity(t))
        pr = inv[0, 0] * yy + inv[0, 1] * xx + inv[0, 2]
        pc = inv[1, 0] * yy + inv[1, 1] * xx + inv[1, 2]
        if t:
            pr = pr + t * amp * np.sin(k[0, 0] * yy + k[0, 1] * xx + phase[0])
            pc = pc + t * amp * np.sin(k[1, 0] * yy + k[1, 1] * xx + phase[1])
        return cells.labels(pr, pc)

    raw = {key: frame_labels(t) for key, t in (("a", 0.0), ("b", 1.0), ("m", 0.5))}
    present = np.unique(np.concatenate([np.unique(v) for v in raw.values()]))
    present = present[present != 1]
    lut = np.ones(cells.rows * cells.cols + 2, dtype=np.int32)
    lut[present] = np.arange(2, present.size + 2, dtype=np.int32)
    names = ["line", "background"] + [
        f"cell_{(p - 2) // cells.cols}_{(p - 2) % cells.cols}" for p in present.tolist()
    ]
    zeros = np.zeros(len(names), dtype=np.int64)
    out = {}
    for key, lab in raw.items():
        lab32 = lut[lab]
        out[key] = render_frame(
            lab32, lab32, 1, line_width, zeros, zeros,
            width_mult=None, gaps=None, scan=None, jpeg_quality=None,
        )  # fmt: skip
    gap = line_width + 2.0
    pairs = r.stroke_pairs(out["a"][1], max_gap=gap) & r.stroke_pairs(out["b"][1], max_gap=gap)
    # per cell: the similarity, translated so that the cell's seed lands exactly where
    # the warp takes it (solve back_map(x) = seed by fixed-point iteration)
    sim = similarity(1.0)
    flat = present - 2
    seeds = cells.seeds.reshape(-1, 2)[flat]
    x = g.apply(sim, seeds)
    for _ in range(6):
        disp = np.stack([amp * np.sin(x @ k[0] + phase[0]), amp * np.sin(x @ k[1] + phase[1])], axis=1)
        x = g.apply(sim, seeds - disp)
    offsets = x - seeds @ sim[:, :2].T
    transforms = {1: frozen(np.eye(2, 3))}
    for i, off in enumerate(offsets, start=2):
        transforms[i] = frozen(np.hstack([sim[:, :2], off[:, None]]))
    order = tuple(range(1, len(names)))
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
        depth_order_a=order,
        depth_order_b=order,
        kind="many",
        seed=seed,
        degradations=(),
        size=size,
        line_width=line_width,
        stroke_gap=gap,
    )
