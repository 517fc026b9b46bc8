"""The articulated character of ``synth``: skeleton, part shapes, depth order, poses.

Coordinates are ``(row, col)`` in image pixels; shapes are built in bone-local ``(u, v)``
units where the character is about 1.05 units tall. "left"/"right" in part names are
the *image* left/right (the character faces the viewer). Bones pointing up (spine,
neck, head) have ``+v`` towards the image left; bones pointing down (arms, legs) have
``+v`` towards the image right.

A pose is the root translation (pelvis position in px), rotation and scale plus one
angle per joint (degrees, relative to the rest pose, positive = away from the body
for shoulders and hips, towards the body for elbows and knees).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import _geometry as g

__all__ = [
    "BASE_PART_NAMES",
    "JOINTS",
    "SHADE_CANDIDATES",
    "Character",
    "Pose",
    "bone_matrices",
    "build_character",
    "depth_order",
    "interpolate_pose",
    "sample_pose_pair",
]

_BG = "background"

# name, parent, joint position in the parent's frame (u, v), rest angle relative to the
# parent (degrees), sign applied to the joint angle.
_BONES: tuple[tuple[str, str | None, tuple[float, float], float, float], ...] = (
    ("pelvis", None, (0.0, 0.0), 0.0, 1.0),
    ("spine", "pelvis", (0.0, 0.0), 0.0, 1.0),
    ("neck", "spine", (0.26, 0.0), 0.0, 1.0),
    ("head", "neck", (0.045, 0.0), 0.0, 1.0),
    ("upper_arm_left", "spine", (0.232, 0.105), -187.0, -1.0),
    ("lower_arm_left", "upper_arm_left", (0.155, 0.0), 0.0, 1.0),
    ("hand_left", "lower_arm_left", (0.145, 0.0), 0.0, 1.0),
    ("upper_arm_right", "spine", (0.232, -0.105), -173.0, 1.0),
    ("lower_arm_right", "upper_arm_right", (0.155, 0.0), 0.0, -1.0),
    ("hand_right", "lower_arm_right", (0.145, 0.0), 0.0, -1.0),
    ("upper_leg_left", "pelvis", (-0.035, 0.052), -182.0, -1.0),
    ("lower_leg_left", "upper_leg_left", (0.23, 0.0), 0.0, 1.0),
    ("foot_left", "lower_leg_left", (0.22, 0.0), 0.0, 1.0),
    ("upper_leg_right", "pelvis", (-0.035, -0.052), -178.0, 1.0),
    ("lower_leg_right", "upper_leg_right", (0.23, 0.0), 0.0, -1.0),
    ("foot_right", "lower_leg_right", (0.22, 0.0), 0.0, -1.0),
)

#: Joint names, in the order of :attr:`Pose.joints` (every bone but the root).
JOINTS: tuple[str, ...] = tuple(b[0] for b in _BONES[1:])

_JOINT_KIND = {j: j.rsplit("_", 1)[0] if j.endswith(("_left", "_right")) else j for j in JOINTS}
# Hard limits and the comfortable range a keyframe A is drawn from (degrees).
_LIMITS = {
    "spine": (-10.0, 10.0), "neck": (-12.0, 12.0), "head": (-18.0, 18.0),
    "upper_arm": (-30.0, 85.0), "lower_arm": (0.0, 125.0), "hand": (-25.0, 25.0),
    "upper_leg": (-12.0, 35.0), "lower_leg": (-10.0, 25.0), "foot": (-12.0, 12.0),
}  # fmt: skip
_COMFORT = {
    "spine": (-5.0, 5.0), "neck": (-6.0, 6.0), "head": (-10.0, 10.0),
    "upper_arm": (0.0, 45.0), "lower_arm": (5.0, 60.0), "hand": (-15.0, 15.0),
    "upper_leg": (0.0, 15.0), "lower_leg": (0.0, 10.0), "foot": (-6.0, 6.0),
}  # fmt: skip
# An arm bent across the torso, used by the depth-change kinds so the arm overlaps it.
_CROSS = {"upper_arm": (-22.0, 2.0), "lower_arm": (88.0, 120.0), "hand": (-10.0, 10.0)}
# Joint changes between A and B: "small" (ca, cc) and "large" (cb, cd) magnitudes.
_SMALL = {"spine": 1.0, "neck": 1.0, "head": 2.5}
_LARGE = {
    "spine": (4.0, 9.0), "neck": (6.0, 11.0), "head": (10.0, 18.0),
    "upper_arm": (25.0, 55.0), "lower_arm": (25.0, 55.0), "hand": (10.0, 25.0),
    "upper_leg": (12.0, 25.0), "lower_leg": (8.0, 20.0), "foot": (6.0, 12.0),
}  # fmt: skip


@dataclass(frozen=True)
class Pose:
    """Root pelvis position (px), rotation (radians), scale and joint angles (degrees)."""

    row: float
    col: float
    angle: float
    scale: float
    joints: tuple[float, ...]


@dataclass(frozen=True)
class Character:
    """Part shapes in bone-local units: ``shapes[name] = (bone, (N, 2) polygon)``."""

    shapes: dict[str, tuple[str, np.ndarray]]
    shade: dict[str, tuple[str, np.ndarray, bool]]  # shade name -> (parent, polygon, inside)
    unit: float  # px per unit at scale 1


def interpolate_pose(a: Pose, b: Pose, t: float) -> Pose:
    """Linear interpolation of every pose parameter."""

    def lerp(x: float, y: float) -> float:
        return (1.0 - t) * x + t * y

    return Pose(
        lerp(a.row, b.row),
        lerp(a.col, b.col),
        lerp(a.angle, b.angle),
        lerp(a.scale, b.scale),
        tuple(lerp(x, y) for x, y in zip(a.joints, b.joints, strict=True)),
    )


def bone_matrices(pose: Pose, unit: float) -> dict[str, np.ndarray]:
    """2x3 matrix per bone taking local ``(u, v, 1)`` units to image ``(row, col)``."""
    angles = dict(zip(JOINTS, pose.joints, strict=True))
    mats: dict[str, np.ndarray] = {}
    world: dict[str, float] = {}
    scale = unit * pose.scale
    for name, parent, offset, rest, sign in _BONES:
        if parent is None:
            world[name] = math.pi + pose.angle
            origin = np.array([pose.row, pose.col])
        else:
            world[name] = world[parent] + math.radians(rest + sign * angles[name])
            origin = g.apply(mats[parent], np.array([offset]))[0]
        mats[name] = g.frame_matrix(origin, world[name], scale)
    return mats


# --------------------------------------------------------------------------- shapes


def _mirror(poly: np.ndarray) -> np.ndarray:
    return poly * np.array([1.0, -1.0])


def build_character(rng: np.random.Generator, unit: float) -> Character:
    """The part shapes, with mild per-case variation of proportions drawn from ``rng``."""
    hs = rng.uniform(1.17, 1.3)  # head size
    bw = rng.uniform(0.93, 1.07)  # body width
    lw = rng.uniform(0.9, 1.1)  # limb width
    tip = rng.uniform(-0.008, 0.008, size=(4, 2))  # fringe tip jitter
    s: dict[str, tuple[str, np.ndarray]] = {}
    # --- legs and body
    for side, sv in (("left", 1.0), ("right", -1.0)):
        out = -sv  # outward in a downward bone's v
        s[f"upper_leg_{side}"] = ("upper_leg_" + side, g.capsule(0.0, 0.23, 0.05 * lw, 0.04 * lw))
        s[f"lower_leg_{side}"] = ("lower_leg_" + side, g.capsule(0.0, 0.22, 0.039 * lw, 0.027 * lw))
        s[f"foot_{side}"] = ("foot_" + side, g.ellipse(0.03, 0.014 * out, 0.032, 0.052))
    s["shorts"] = ("pelvis", np.array(
        [(0.015, 0.084), (-0.05, 0.098), (-0.13, 0.108), (-0.142, 0.0),
         (-0.13, -0.108), (-0.05, -0.098), (0.015, -0.084)]) * np.array([1.0, bw]))  # fmt: skip
    s["neck"] = ("neck", np.array([(-0.03, 0.026), (0.075, 0.026), (0.075, -0.026), (-0.03, -0.026)]))
    torso_l = np.array([(0.03, 0.08), (0.12, 0.084), (0.2, 0.098), (0.245, 0.108), (0.262, 0.085),
                        (0.268, 0.03)]) * np.array([1.0, bw])  # fmt: skip
    s["torso"] = ("spine", np.vstack([torso_l, _mirror(torso_l)[::-1]]))
    for i, u in enumerate((0.085, 0.135, 0.185), start=1):
        s[f"button_{i}"] = ("spine", g.ellipse(u, 0.0, 0.0095, 0.0095, n=20))
    s["belt"] = ("spine", np.array([(-0.005, 0.087), (0.04, 0.087), (0.04, -0.087), (-0.005, -0.087)])
                 * np.array([1.0, bw]))  # fmt: skip
    s["buckle"] = ("spine", np.array([(0.003, 0.022), (0.033, 0.022), (0.033, -0.022), (0.003, -0.022)]))
    # --- arms
    for side in ("left", "right"):
        s[f"upper_arm_{side}"] = (f"upper_arm_{side}", g.capsule(0.0, 0.155, 0.033 * lw, 0.028 * lw))
        sleeve = np.vstack([g.arc(0.0, 0.0, 0.042, 0.042, 90.0, 270.0, 12),
                            [(0.072, -0.044), (0.072, 0.044)]])  # fmt: skip
        s[f"sleeve_{side}"] = (f"upper_arm_{side}", sleeve)
        s[f"lower_arm_{side}"] = (f"lower_arm_{side}", g.capsule(0.0, 0.145, 0.027 * lw, 0.021 * lw))
        s[f"hand_{side}"] = (f"hand_{side}", g.ellipse(0.038, 0.0, 0.042, 0.03, n=28))
    # --- collar
    collar = np.array([(0.27, 0.002), (0.272, 0.05), (0.247, 0.062), (0.2, 0.008)])
    s["collar_left"] = ("spine", collar)
    s["collar_right"] = ("spine", _mirror(collar)[::-1])
    # --- head (scaled by hs about the chin)
    head: dict[str, np.ndarray] = {}
    t = np.radians(np.linspace(0.0, 360.0, 56, endpoint=False))
    fu = 0.105 + 0.105 * np.cos(t)
    fv = 0.09 * np.sin(t) * np.where(fu < 0.105, 0.5 + 0.5 * np.clip(fu / 0.105, 0, 1) ** 0.7, 1.0)
    head["head"] = np.stack([fu, fv], axis=1)
    cap = (0.118, 0.0, 0.128, 0.112)
    head["hair_back"] = np.vstack(
        [g.arc(*cap, 100.0, -100.0, 36), [(-0.02, -0.113), (-0.035, -0.07), (-0.035, 0.07), (-0.02, 0.113)]]
    )
    tufts = (
        (83.0, 37.0, [(0.152, 0.06), (0.07, 0.103)]),
        (40.0, -3.0, [(0.178, -0.004), (0.142, 0.025), (0.18, 0.055)]),
        (0.0, -42.0, [(0.172, -0.06), (0.138, -0.032), (0.178, -0.005)]),
        (-38.0, -83.0, [(0.07, -0.103), (0.152, -0.06)]),
    )
    for i, (t0, t1, lower) in enumerate(tufts):
        low = np.array(lower, dtype=np.float64)
        k = 1 if len(low) == 3 else (1 if i == 0 else 0)
        low[k] += tip[i]
        head[f"fringe_{i + 1}"] = np.vstack([g.arc(*cap, t0, t1, 14), low])
    strand = np.array([(0.15, 0.09), (0.1, 0.097), (0.03, 0.103), (-0.012, 0.108), (0.035, 0.086),
                       (0.1, 0.077), (0.14, 0.072)])  # fmt: skip
    head["side_strand_left"] = strand
    head["side_strand_right"] = _mirror(strand)[::-1]
    curve = np.array([(0.232, 0.01), (0.262, 0.004), (0.29, -0.012), (0.302, -0.035), (0.296, -0.055)])
    head["ahoge"] = g.band(curve, np.linspace(0.011, 0.005, len(curve)))
    for side, sv in (("left", 1.0), ("right", -1.0)):
        head[f"eye_white_{side}"] = g.ellipse(0.075, 0.039 * sv, 0.028, 0.024, n=36)
        head[f"iris_{side}"] = g.ellipse(0.074, 0.037 * sv, 0.0205, 0.0135, n=32)
        head[f"pupil_{side}"] = g.ellipse(0.073, 0.037 * sv, 0.0085, 0.0055, n=20)
        head[f"lid_{side}"] = g.band(g.arc(0.075, 0.039 * sv, 0.028, 0.024, -75.0, 75.0, 18), 0.0055)
        head[f"brow_{side}"] = g.band(g.arc(0.076, 0.038 * sv, 0.048, 0.03, -36.0, 36.0, 12), 0.0058)
    head["mouth"] = g.ellipse(0.03, 0.0, 0.0085, 0.016, n=24)
    for name, poly in head.items():
        s[name] = ("head", poly * hs)
    # --- shade (blue, crescent: parent minus a copy shifted towards the light) and
    # highlight (red, parent intersected with a band) candidates
    light = 1.0 if rng.random() < 0.5 else -1.0  # +1: light from the image left
    shade: dict[str, tuple[str, np.ndarray, bool]] = {}
    for name, du, dv in _SHADE_SPEC:
        bone, poly = s[name]
        up = bone in ("pelvis", "spine", "neck", "head")
        off = np.array([du, dv * light * (1.0 if up else -1.0)])
        shade[f"{name}.shade"] = (name, poly + off, False)
    band_curve = g.arc(0.118, 0.0, 0.1, 0.09, 42.0, -42.0, 16) * hs
    for name in ("fringe_2", "fringe_3"):
        shade[f"{name}.highlight"] = (name, g.band(band_curve, 0.0095 * hs), True)
    return Character(shapes=s, shade=shade, unit=unit)


# (parent part, du, dv): local offset of the lit copy; dv is flipped by the light side.
_SHADE_SPEC: tuple[tuple[str, float, float], ...] = (
    ("torso", -0.01, 0.05), ("shorts", 0.0, 0.05), ("head", 0.02, 0.012), ("neck", 0.0, 0.022),
    ("hair_back", 0.0, 0.045), ("upper_arm_left", 0.0, 0.026), ("upper_arm_right", 0.0, 0.026),
    ("lower_arm_left", 0.0, 0.021), ("lower_arm_right", 0.0, 0.021), ("sleeve_left", 0.0, 0.032),
    ("sleeve_right", 0.0, 0.032), ("upper_leg_left", 0.0, 0.038), ("upper_leg_right", 0.0, 0.038),
    ("lower_leg_left", 0.0, 0.03), ("lower_leg_right", 0.0, 0.03),
)  # fmt: skip
#: Names of all shade/highlight parts that the ``"shade"`` degradation may add.
SHADE_CANDIDATES: tuple[str, ...] = tuple(f"{n}.shade" for n, _, _ in _SHADE_SPEC) + (
    "fringe_2.highlight",
    "fringe_3.highlight",
)

# ---------------------------------------------------------------------- depth order

_LEGS = tuple(f"{p}_{s}" for s in ("left", "right") for p in ("upper_leg", "lower_leg", "foot"))
_BODY = ("shorts", "neck", "torso", "button_1", "button_2", "button_3", "belt", "buckle")
_HEAD = (
    "collar_left", "collar_right", "head",
    "eye_white_left", "iris_left", "pupil_left", "lid_left",
    "eye_white_right", "iris_right", "pupil_right", "lid_right",
    "brow_left", "brow_right", "mouth", "side_strand_left", "side_strand_right",
    "fringe_1", "fringe_2", "fringe_3", "fringe_4", "ahoge",
)  # fmt: skip


def _arm(side: str) -> tuple[str, ...]:
    return (f"upper_arm_{side}", f"sleeve_{side}", f"lower_arm_{side}", f"hand_{side}")


def depth_order(behind: frozenset[str] = frozenset()) -> tuple[str, ...]:
    """Part names back to front; arms whose side is in ``behind`` go behind the body."""
    back = tuple(p for s in ("left", "right") if s in behind for p in _arm(s))
    front = tuple(p for s in ("left", "right") if s not in behind for p in _arm(s))
    return (_BG, "hair_back", *back, *_LEGS, *_BODY, *front, *_HEAD)


#: Base part names in id order (id = index + 1; id 1 is the background).
BASE_PART_NAMES: tuple[str, ...] = depth_order()

# ---------------------------------------------------------------------------- poses


def _joint_index(name: str) -> int:
    return JOINTS.index(name)


def _move(rng: np.random.Generator, x: float, lo: float, hi: float, mag: float) -> float:
    """``x`` moved by ``mag`` towards the side with room (random if both), clipped."""
    up, down = hi - x, x - lo
    if up >= mag and down >= mag:
        sign = 1.0 if rng.random() < 0.5 else -1.0
    else:
        sign = 1.0 if up >= down else -1.0
    return float(np.clip(x + sign * mag, lo, hi))


def _bbox(char: Character, pose: Pose) -> np.ndarray:
    mats = bone_matrices(pose, char.unit)
    pts = np.vstack([g.apply(mats[b], p) for b, p in char.shapes.values()])
    return np.array([pts[:, 0].min(), pts[:, 1].min(), pts[:, 0].max(), pts[:, 1].max()])


def _fits(char: Character, pose: Pose, size: tuple[int, int], margin: float) -> bool:
    r0, c0, r1, c1 = _bbox(char, pose)
    h, w = size
    return r0 >= margin * h and c0 >= margin * w and r1 <= (1 - margin) * h and c1 <= (1 - margin) * w


def _centre(char: Character, pose: Pose, size: tuple[int, int], offset: float) -> Pose:
    """Shift the root so the bounding box is vertically centred in frame, plus ``offset``."""
    r0, c0, r1, c1 = _bbox(char, pose)
    dr = size[0] / 2.0 - (r0 + r1) / 2.0 + offset
    return Pose(pose.row + dr, pose.col, pose.angle, pose.scale, pose.joints)


def _clamp_into(char: Character, pose: Pose, size: tuple[int, int], margin: float) -> Pose:
    r0, c0, r1, c1 = _bbox(char, pose)
    h, w = size
    dr = max(margin * h - r0, 0.0) - max(r1 - (1 - margin) * h, 0.0)
    dc = max(margin * w - c0, 0.0) - max(c1 - (1 - margin) * w, 0.0)
    return Pose(pose.row + dr, pose.col + dc, pose.angle, pose.scale, pose.joints)


def sample_pose_pair(
    kind: str, rng: np.random.Generator, char: Character, size: tuple[int, int]
) -> tuple[Pose, Pose, frozenset[str], frozenset[str]]:
    """Poses A and B for ``kind`` and the sets of arm sides drawn behind the body."""
    h, w = size
    joints = []
    for j in JOINTS:
        joints.append(rng.uniform(*_COMFORT[_JOINT_KIND[j]]))
    behind_a: frozenset[str] = frozenset()
    behind_b: frozenset[str] = frozenset()
    swap = kind in ("cc", "cd")
    side = "left" if rng.random() < 0.5 else "right"
    if swap:
        for part in ("upper_arm", "lower_arm", "hand"):
            joints[_joint_index(f"{part}_{side}")] = rng.uniform(*_CROSS[part])
        if rng.random() < 0.5:
            behind_a = frozenset([side])
        else:
            behind_b = frozenset([side])
    pose_a = Pose(
        row=h * 0.5,
        col=w * rng.uniform(0.42, 0.58),
        angle=math.radians(float(np.clip(rng.normal(0.0, 2.5), -5.0, 5.0))),
        scale=rng.uniform(0.93, 1.02),
        joints=tuple(float(x) for x in joints),
    )
    pose_a = _centre(char, pose_a, size, rng.uniform(-0.02, 0.02) * h)
    pose_a = _clamp_into(char, pose_a, size, 0.01)
    large = kind in ("cb", "cd")
    jb = list(pose_a.joints)
    for i, j in enumerate(JOINTS):
        k = _JOINT_KIND[j]
        lo, hi = _LIMITS[k]
        crossing = swap and j.endswith(side) and k in _CROSS
        if crossing:
            lo, hi = _CROSS[k]
        if large:
            mag = rng.uniform(*_LARGE[k]) * (0.5 if crossing else 1.0)
            jb[i] = _move(rng, jb[i], lo, hi, mag)
        else:
            m = _SMALL.get(k, 2.5)
            jb[i] = float(np.clip(jb[i] + rng.uniform(-m, m), lo, hi))
    if large:
        rot = math.radians(rng.uniform(5.0, 12.0) * (1 if rng.random() < 0.5 else -1))
        scale = pose_a.scale * rng.uniform(0.9, 1.08)
        mag = rng.uniform(0.09, 0.18) * w
        best = None
        for _ in range(12):
            phi = rng.uniform(0.0, 2.0 * math.pi)
            cand = Pose(pose_a.row + mag * math.sin(phi) * 0.5, pose_a.col + mag * math.cos(phi),
                        pose_a.angle + rot, scale, tuple(jb))  # fmt: skip
            if _fits(char, cand, size, 0.0):
                best = cand
                break
        if best is None:
            best = _clamp_into(char, cand, size, 0.0)
        pose_b = best
    else:
        pose_b = Pose(
            pose_a.row + rng.uniform(-4.0, 4.0),
            pose_a.col + rng.uniform(-4.0, 4.0),
            pose_a.angle + math.radians(rng.uniform(-1.0, 1.0)),
            pose_a.scale * rng.uniform(0.99, 1.01),
            tuple(jb),
        )
    return pose_a, pose_b, behind_a, behind_b
