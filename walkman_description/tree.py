"""The walking model of one variant, the intermediate both the URDF and the MJCF are written from.

:func:`build_tree` takes the transcribed figures (:mod:`walkman_description.params`), keeps the
links of the variant, lumps every link hanging on a fixed joint into the body of its actuated
parent (parallel-axis theorem), renames the pelvis ``base_link``, attaches the REP-120 frames and
adds rough primitive shapes. Bodies come depth first with the children of a body in joint-name
order: that is the order in which Pinocchio's URDF parser (urdfdom keeps joints in a sorted map)
meets the joints, and the MJCF is written in the same order, so the joint order is one and the
same in both models.
"""

import dataclasses
from collections import defaultdict
from dataclasses import dataclass

import numpy as np

from walkman_description._spatial import (
    Array,
    matrix_to_rpy,
    merge_inertials,
    rotation_z_to,
    rpy_to_matrix,
)
from walkman_description.errors import DescriptionError
from walkman_description.feet import check_foot_size, foot_box
from walkman_description.params import (
    DEFAULT_FOOT_SIZE,
    FRAMES,
    JOINTS,
    LINKS,
    PELVIS,
    VARIANT_LINKS,
    Inertial,
    JointFigure,
    Vec3,
)

VARIANTS = ("lower_body", "full_body")
BASE_LINK = "base_link"
ROOT_JOINT = "root_joint"  # the free-flyer's name in Pinocchio and the free joint's in MuJoCo

# Rough boxes for the bulky links: original link -> (full size [m], centre in that link [m]).
_BOXES: dict[str, tuple[Vec3, Vec3]] = {
    "Waist": ((0.22, 0.30, 0.14), (-0.02, 0.0, 0.03)),
    "PelvisWeightBench": ((0.06, 0.06, 0.39), (0.0, 0.0, 0.195)),
    "ExtraWeight": ((0.30, 0.30, 0.15), (0.0, 0.0, 0.075)),
    "DWYTorso": ((0.22, 0.36, 0.36), (0.0, 0.0, 0.12)),
    "backpack": ((0.16, 0.30, 0.22), (0.0, 0.0, 0.0)),
    "multisense/head": ((0.12, 0.15, 0.12), (-0.075, 0.0, 0.028)),
    "LSoftHandLink": ((0.06, 0.10, 0.18), (0.0, 0.0, -0.15)),
    "RSoftHandLink": ((0.06, 0.10, 0.18), (0.0, 0.0, -0.15)),
}
_ARM_PARTS = ("Sh", "Elb", "Forearm", "Wr", "Neck")
_FEET = {"LFoot": "left", "RFoot": "right"}


@dataclass(frozen=True)
class Shape:
    """A primitive shape rigidly attached to a body.

    Attributes:
        kind: ``"box"``, ``"capsule"`` or ``"sphere"``.
        size: box: full lengths (x, y, z); capsule: (radius, length of the axis segment);
            sphere: (radius,) [m].
        pos: centre in the body frame [m].
        rpy: orientation in the body frame [rad] (a capsule's axis is its local z).
    """

    kind: str
    size: tuple[float, ...]
    pos: Vec3
    rpy: Vec3 = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class Frame:
    """A named frame rigidly attached to a body (URDF: massless link; MJCF: site).

    Attributes:
        name: frame name (``l_sole``...).
        pos: origin in the body frame [m].
        rpy: orientation in the body frame [rad].
    """

    name: str
    pos: Vec3
    rpy: Vec3 = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class Body:
    """One rigid body of the model (an actuated link with everything welded to it).

    Attributes:
        name: URDF link name = MJCF body name.
        parent: parent body name, None for ``base_link``.
        joint: the revolute joint into this body (its ``xyz``/``rpy`` place the body in the
            parent body), None for ``base_link`` (free-floating).
        inertial: lumped mass properties in the body frame.
        frames: named frames on the body.
        visuals: rough visual shapes.
        collisions: collision shapes (the foot boxes only).
    """

    name: str
    parent: str | None
    joint: JointFigure | None
    inertial: Inertial
    frames: tuple[Frame, ...]
    visuals: tuple[Shape, ...]
    collisions: tuple[Shape, ...]


@dataclass(frozen=True)
class RobotTree:
    """The bodies of one variant, depth first, children in joint-name order.

    Attributes:
        variant: ``"lower_body"`` or ``"full_body"``.
        foot_size: (length, width) of the foot boxes [m].
        bodies: all bodies, ``base_link`` first.
    """

    variant: str
    foot_size: tuple[float, float]
    bodies: tuple[Body, ...]

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Actuated joint names in model order."""
        return tuple(b.joint.name for b in self.bodies if b.joint is not None)

    @property
    def joints(self) -> tuple[JointFigure, ...]:
        """Actuated joints in model order."""
        return tuple(b.joint for b in self.bodies if b.joint is not None)

    @property
    def total_mass(self) -> float:
        """Sum of the body masses [kg]."""
        return sum(b.inertial.mass for b in self.bodies)


def check_variant(variant: str) -> str:
    """Return ``variant`` if it is known.

    Raises:
        DescriptionError: ``variant`` is not in :data:`VARIANTS`.
    """
    if variant not in VARIANTS:
        raise DescriptionError(f"unknown variant {variant!r}; expected one of {VARIANTS}")
    return variant


def _vec(a: Array) -> Vec3:
    return (float(a[0]), float(a[1]), float(a[2]))


def _capsule(start: Array, end: Array, radius: float) -> Shape:
    """A capsule around the segment start -> end (body frame)."""
    d = end - start
    rpy = matrix_to_rpy(rotation_z_to(d))
    return Shape(
        "capsule", (radius, float(np.linalg.norm(d))), _vec(0.5 * (start + end)), _vec(rpy)
    )


def _shapes(
    link: str,
    members: list[tuple[str, Array, Array]],
    ends: list[Array],
    foot_size: tuple[float, float],
) -> tuple[tuple[Shape, ...], tuple[Shape, ...]]:
    """Rough visuals and the collision shapes of the body whose original link is ``link``."""
    radius = 0.035 if any(part in link for part in _ARM_PARTS) else 0.045
    visuals = [_capsule(np.zeros(3), e, radius) for e in ends if np.linalg.norm(e) > 0.02]
    for name, R, p in members:
        if name in _BOXES:
            size, center = _BOXES[name]
            visuals.append(
                Shape("box", size, _vec(p + R @ np.asarray(center)), _vec(matrix_to_rpy(R)))
            )
    collisions: list[Shape] = []
    if link in _FEET:
        sole = next(np.asarray(f.xyz) for f in FRAMES if f.link == link and f.name.endswith("sole"))
        size, center = foot_box(_FEET[link], foot_size)
        box = Shape("box", size, _vec(sole + np.asarray(center)))
        collisions.append(box)
        visuals += [box, _capsule(np.zeros(3), sole + np.array([0.0, 0.0, size[2]]), radius)]
    if not visuals:
        visuals.append(Shape("sphere", (radius,), (0.0, 0.0, 0.0)))
    return tuple(visuals), tuple(collisions)


def build_tree(
    variant: str = "lower_body", foot_size: tuple[float, float] = DEFAULT_FOOT_SIZE
) -> RobotTree:
    """Assemble the model of one variant.

    Args:
        variant: ``"lower_body"`` or ``"full_body"``.
        foot_size: (length, width) of the foot boxes [m].

    Returns:
        The variant's bodies with lumped inertias, frames and shapes.

    Raises:
        DescriptionError: unknown variant or bad foot size.
    """
    links = VARIANT_LINKS[check_variant(variant)]
    size = check_foot_size(foot_size)
    by_parent: dict[str, list[JointFigure]] = defaultdict(list)
    for joint in sorted(JOINTS, key=lambda j: j.name):
        if joint.parent in links and joint.child in links:
            by_parent[joint.parent].append(joint)
    bodies: list[Body] = []

    def visit(link: str, parent: str | None, joint_in: JointFigure | None) -> None:
        name = BASE_LINK if link == PELVIS else link
        members: list[tuple[str, Array, Array]] = []
        outgoing: list[tuple[JointFigure, Array, Array, str]] = []

        def collect(member: str, R: Array, p: Array) -> None:
            members.append((member, R, p))
            for joint in by_parent[member]:
                R_child = R @ rpy_to_matrix(joint.rpy)
                p_child = p + R @ np.asarray(joint.xyz)
                if joint.is_fixed:
                    collect(joint.child, R_child, p_child)
                else:
                    outgoing.append((joint, R_child, p_child, member))

        collect(link, np.eye(3), np.zeros(3))
        inertial = merge_inertials([(LINKS[m], R, p) for m, R, p in members])
        frames = tuple(
            Frame(f.name, _vec(p + R @ np.asarray(f.xyz)), _vec(matrix_to_rpy(R)))
            for m, R, p in members
            for f in FRAMES
            if f.link == m
        )
        visuals, collisions = _shapes(link, members, [p for _, _, p, _ in outgoing], size)
        bodies.append(Body(name, parent, joint_in, inertial, frames, visuals, collisions))
        for joint, R, p, member in sorted(outgoing, key=lambda item: item[0].name):
            if member != link:  # hangs on a welded link: re-express its origin in this body
                joint = dataclasses.replace(joint, xyz=_vec(p), rpy=_vec(matrix_to_rpy(R)))
            assert joint.axis is not None
            axis = _vec(np.asarray(joint.axis) / np.linalg.norm(joint.axis))  # one unit axis
            visit(joint.child, name, dataclasses.replace(joint, parent=name, axis=axis))

    visit(PELVIS, None, None)
    return RobotTree(variant, size, tuple(bodies))
