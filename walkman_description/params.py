"""The WALK-MAN figures: the one parameter source of the URDF and the MJCF.

Source: the public BIGMAN/WALK-MAN URDFs (Istituto Italiano di Tecnologia, IIT; BSD licence;
authors E. Mingo Hoffman and S. Xin), as redistributed in robotlearn/pyrobolearn under
``pyrobolearn/robots/urdfs/walkman/``. The numbers below were transcribed from them once and are
the project's own copy; nothing reads the original files at run time.

Only what a walking model needs is kept: the links carrying mass, the actuated (revolute) joints,
the fixed joints of the massive links that get merged into their parent, and a few frames.
Massless links of the original (toe and foot-corner frames, cameras, LEDs, ``l_ankle``...) are
dropped; the foot corners live on as :func:`walkman_description.feet.sole_rectangle`.
The original's own notes say its velocity and effort limits are not the real ones.

Conventions (URDF's): SI units; a joint's ``xyz``/``rpy`` place the child frame in the parent
frame (``rpy`` = fixed-axis roll, pitch, yaw); the joint axis is expressed in the child frame;
``com`` and the inertia (about the CoM, link axes) are in the link frame. Left and right are
transcribed as given, not mirrored: the original's feet are not exact mirror images.
"""

from dataclasses import dataclass

from walkman_description.inertials import (
    LEG_LINKS,
    LINKS,
    LOAD_LINKS,
    PELVIS_LINKS,
    UPPER_LINKS,
    Inertial,
    Vec3,
)


@dataclass(frozen=True)
class JointFigure:
    """One joint of the original URDF.

    Attributes:
        name: WALK-MAN joint name.
        parent: parent link name.
        child: child link name.
        xyz: child frame origin in the parent frame [m].
        rpy: child frame orientation, URDF fixed-axis roll-pitch-yaw [rad].
        axis: rotation axis in the child frame (unit), None for a fixed joint.
        limits: (lower [rad], upper [rad], velocity [rad/s], effort [N m]), None if fixed.
        damping: viscous joint damping [N m s/rad].
    """

    name: str
    parent: str
    child: str
    xyz: Vec3
    rpy: Vec3 = (0.0, 0.0, 0.0)
    axis: Vec3 | None = None
    limits: tuple[float, float, float, float] | None = None
    damping: float = 0.0

    @property
    def is_fixed(self) -> bool:
        """True for a fixed joint (merged away by the model builder)."""
        return self.axis is None


@dataclass(frozen=True)
class FrameFigure:
    """A named frame (REP-120 name) rigidly attached to a link of the original.

    Attributes:
        name: project frame name (``l_sole``...).
        link: the original link it is attached to.
        xyz: its origin in that link frame [m] (axes parallel to the link's).
        source: the original's name for it.
    """

    name: str
    link: str
    xyz: Vec3
    source: str


_X: Vec3 = (1.0, 0.0, 0.0)
_Y: Vec3 = (0.0, 1.0, 0.0)
_Z: Vec3 = (0.0, 0.0, 1.0)


def _rev(
    name: str,
    parent: str,
    child: str,
    xyz: Vec3,
    axis: Vec3,
    limits: tuple[float, float, float, float],
    damping: float,
    rpy: Vec3 = (0.0, 0.0, 0.0),
) -> JointFigure:
    """A revolute joint; ``limits`` = (lower, upper, velocity, effort)."""
    return JointFigure(name, parent, child, xyz, rpy, axis, limits, damping)


def _fixed(
    name: str, parent: str, child: str, xyz: Vec3, rpy: Vec3 = (0.0, 0.0, 0.0)
) -> JointFigure:
    """A fixed joint of a massive link (merged into its parent)."""
    return JointFigure(name, parent, child, xyz, rpy)


PELVIS = "Waist"
"""The original's pelvis link; the project calls it ``base_link``."""

# (lower, upper, velocity, effort), damping.
LEG_JOINTS: tuple[JointFigure, ...] = (
    _rev(
        "LHipLat",
        "Waist",
        "LHipMot",
        (0.1059, 0.06, 0.0),
        _X,
        (-0.697778, 0.87222, 6.283, 220.0),
        3.0,
    ),
    _rev(
        "LHipYaw",
        "LHipMot",
        "LThighUpLeg",
        (-0.0889, 0.121032, -0.217872),
        _Z,
        (-0.872222, 1.57, 6.283, 120.0),
        3.0,
    ),
    _rev(
        "LHipSag",
        "LThighUpLeg",
        "LThighLowLeg",
        (0.0, 0.0, 0.0),
        _Y,
        (-2.09333, 1.046667, 6.283, 220.0),
        3.0,
    ),
    _rev(
        "LKneeSag",
        "LThighLowLeg",
        "LLowLeg",
        (0.0, 0.0, -0.356),
        _Y,
        (0.0, 2.442222, 6.283, 220.0),
        3.0,
    ),
    _rev(
        "LAnkSag",
        "LLowLeg",
        "LFootmot",
        (0.0, 0.0, -0.4),
        _Y,
        (-1.39556, 0.697778, 6.283, 220.0),
        3.0,
    ),
    _rev("LAnkLat", "LFootmot", "LFoot", (0.0, 0.0, 0.0), _X, (-0.785, 0.785, 6.283, 120.0), 3.0),
    _rev(
        "RHipLat",
        "Waist",
        "RHipMot",
        (0.1059, -0.06, 0.0),
        _X,
        (-0.87222, 0.697778, 6.283, 220.0),
        3.0,
    ),
    _rev(
        "RHipYaw",
        "RHipMot",
        "RThighUpLeg",
        (-0.0889, -0.121032, -0.217872),
        _Z,
        (-1.57, 0.872222, 6.283, 120.0),
        3.0,
    ),
    _rev(
        "RHipSag",
        "RThighUpLeg",
        "RThighLowLeg",
        (0.0, 0.0, 0.0),
        _Y,
        (-2.09333, 1.046667, 6.283, 220.0),
        3.0,
    ),
    _rev(
        "RKneeSag",
        "RThighLowLeg",
        "RLowLeg",
        (0.0, 0.0, -0.356),
        _Y,
        (0.0, 2.442222, 6.283, 220.0),
        3.0,
    ),
    _rev(
        "RAnkSag",
        "RLowLeg",
        "RFootmot",
        (0.0, 0.0, -0.4),
        _Y,
        (-1.39556, 0.697778, 6.283, 220.0),
        3.0,
    ),
    _rev("RAnkLat", "RFootmot", "RFoot", (0.0, 0.0, 0.0), _X, (-0.785, 0.785, 6.283, 120.0), 3.0),
)

_WAIST_LAT: Vec3 = (0.89879991307, 0.0, 0.43835911792)
_SH_L: Vec3 = (0.0, 0.743144825, 0.669130606)
_SH_R: Vec3 = (0.0, 0.743144825, -0.669130606)

UPPER_JOINTS: tuple[JointFigure, ...] = (
    _rev(
        "WaistLat",
        "Waist",
        "DWL",
        (0.1115, 0.0, 0.195982),
        _WAIST_LAT,
        (-0.610865238196, 0.610865238196, 6.283, 500.0),
        3.0,
    ),
    _rev(
        "WaistSag",
        "DWL",
        "DWS",
        (0.0, 0.0, 0.0),
        _Y,
        (-0.349065850398, 1.39626340159, 6.283, 500.0),
        3.0,
    ),
    _rev(
        "WaistYaw",
        "DWS",
        "DWYTorso",
        (0.0, 0.0, 0.22275),
        _Z,
        (-2.84488668074, 2.84488668074, 6.283, 500.0),
        3.0,
    ),
    _rev(
        "NeckYawj",
        "DWYTorso",
        "NeckYaw",
        (0.0, 0.0, 0.0),
        _Z,
        (-0.610865238196, 0.610865238196, 6.283, 120.0),
        0.7,
    ),
    _rev(
        "NeckPitchj",
        "NeckYaw",
        "NeckPitch",
        (0.0, 0.0, 0.1155),
        _Y,
        (-0.261799387798, 1.04719755119, 6.283, 120.0),
        0.7,
    ),
    _rev(
        "LShSag",
        "DWYTorso",
        "LShp",
        (0.045646, 0.219164, 0.001531),
        _SH_L,
        (-2.87979326578, 2.79252680318, 6.283, 120.0),
        3.0,
        rpy=(0.0, 0.0, -0.3491),
    ),
    _rev(
        "LShLat",
        "LShp",
        "LShr",
        (0.0, 0.116568264, 0.03364),
        _X,
        (0.0872664625995, 3.8571776469, 6.283, 120.0),
        3.0,
    ),
    _rev(
        "LShYaw",
        "LShr",
        "LShy",
        (0.0, 0.0, -0.222),
        _Z,
        (-2.84488668074, 2.84488668074, 6.283, 120.0),
        3.0,
    ),
    _rev(
        "LElbj",
        "LShy",
        "LElb",
        (0.036, 0.0, -0.15),
        _Y,
        (-2.96705972838, 0.593411945677, 6.283, 60.0),
        3.0,
    ),
    _rev(
        "LForearmPlate",
        "LElb",
        "LForearm",
        (-0.075, 0.0, -0.1955),
        _Z,
        (-2.529, 2.529, 6.283, 60.0),
        0.03,
    ),
    _rev("LWrj1", "LForearm", "LWrMot2", (0.0, 0.0, 0.0), _Y, (-1.48, 1.48, 6.283, 60.0), 0.03),
    _rev("LWrj2", "LWrMot2", "LWrMot3", (0.0, 0.0, -0.092), _X, (-1.48, 1.48, 6.283, 60.0), 0.03),
    _rev(
        "RShSag",
        "DWYTorso",
        "RShp",
        (0.045646, -0.219164, 0.001531),
        _SH_R,
        (-2.84488668074, 2.8099800957, 6.283, 120.0),
        3.0,
        rpy=(0.0, 0.0, 0.3491),
    ),
    _rev(
        "RShLat",
        "RShp",
        "RShr",
        (0.0, -0.116568264, 0.03364),
        _X,
        (-3.8571776469, -0.122173047639, 6.283, 120.0),
        3.0,
    ),
    _rev(
        "RShYaw",
        "RShr",
        "RShy",
        (0.0, 0.0, -0.222),
        _Z,
        (-2.86233997326, 2.82743338822, 6.283, 120.0),
        3.0,
    ),
    _rev(
        "RElbj",
        "RShy",
        "RElb",
        (0.036, 0.0, -0.15),
        _Y,
        (-2.96705972838, 0.593411945677, 6.283, 60.0),
        3.0,
    ),
    _rev(
        "RForearmPlate",
        "RElb",
        "RForearm",
        (-0.075, 0.0, -0.1955),
        _Z,
        (-2.529, 2.529, 6.283, 60.0),
        0.03,
    ),
    _rev("RWrj1", "RForearm", "RWrMot2", (0.0, 0.0, 0.0), _Y, (-1.48, 1.48, 6.283, 60.0), 0.03),
    _rev("RWrj2", "RWrMot2", "RWrMot3", (0.0, 0.0, -0.092), _X, (-1.48, 1.48, 6.283, 60.0), 0.03),
)

PELVIS_FIXED: tuple[JointFigure, ...] = (
    _fixed("imu_joint", "Waist", "imu_link", (0.0535, 0.0, 0.0601)),
    _fixed("imu_joint2", "Waist", "imu_link2", (0.0135, 0.0, 0.0601)),
)

LOAD_FIXED: tuple[JointFigure, ...] = (
    _fixed(
        "PelvisWeightBench_joint",
        "Waist",
        "PelvisWeightBench",
        (-0.035, 0.0, 0.075),
        rpy=(0.0, 0.0, 1.57079632679),
    ),
    _fixed("ExtraWeight_joint", "PelvisWeightBench", "ExtraWeight", (0.0, 0.0, 0.39)),
)

UPPER_FIXED: tuple[JointFigure, ...] = (
    _fixed("torso_protection_joint", "DWYTorso", "TorsoProtections", (0.0, 0.0, 0.0)),
    _fixed("backpack_joint", "DWYTorso", "backpack", (-0.185, 0.0, -0.025)),
    _fixed("neck_joint", "NeckPitch", "multisense/head", (0.08765, 0.0, 0.06475)),
    _fixed("hokuyo_joint", "multisense/head", "multisense/hokuyo_link", (-0.0446, 0.0, 0.088)),
    _fixed("head_imu_joint", "multisense/head", "multisense/head_imu_link", (-0.0475, 0.035, 0.0)),
    _fixed("l_handj", "LWrMot3", "LSoftHandLink", (0.0, 0.0, 0.0)),
    _fixed("r_handj", "RWrMot3", "RSoftHandLink", (0.0, 0.0, 0.0)),
)

JOINTS: tuple[JointFigure, ...] = (
    LEG_JOINTS + UPPER_JOINTS + PELVIS_FIXED + LOAD_FIXED + UPPER_FIXED
)

FRAMES: tuple[FrameFigure, ...] = (
    FrameFigure("l_sole", "LFoot", (0.0, 0.0, -0.1435), source="l_sole"),
    FrameFigure("r_sole", "RFoot", (0.0, 0.0, -0.1435), source="r_sole"),
    FrameFigure("l_foot_ft", "LFoot", (0.005, 0.0, -0.107), source="l_leg_ft"),
    FrameFigure("r_foot_ft", "RFoot", (0.005, 0.0, -0.107), source="r_leg_ft"),
    FrameFigure("imu_link", "imu_link", (0.0, 0.0, 0.0), source="imu_link"),
)

# Feet, from the original's foot corner frames (l_foot_{upper,lower}_{left,right}_link):
# in the sole frame the left footprint spans x in [-0.16, 0.16], y in [-0.07, 0.09]; the
# right one is its mirror image. The original's collision box is 0.015 m thick.
FOOT_CENTER_Y_LEFT = 0.01  # [m] footprint centre in the left sole frame (right: -0.01)
FOOT_BOX_HEIGHT = 0.015  # [m]
DEFAULT_FOOT_SIZE: tuple[float, float] = (0.32, 0.16)  # [m] (length, width)
NARROW_FOOT_SIZE: tuple[float, float] = (0.32, 0.02)  # [m] the thesis' narrow feet

VARIANT_LINKS: dict[str, frozenset[str]] = {
    "lower_body": frozenset({**PELVIS_LINKS, **LOAD_LINKS, **LEG_LINKS}),
    "full_body": frozenset({**PELVIS_LINKS, **LEG_LINKS, **UPPER_LINKS}),
}
"""The original links each variant keeps (a joint belongs to a variant if both ends do)."""

__all__ = [
    "DEFAULT_FOOT_SIZE",
    "FOOT_BOX_HEIGHT",
    "FOOT_CENTER_Y_LEFT",
    "FRAMES",
    "JOINTS",
    "LINKS",
    "NARROW_FOOT_SIZE",
    "PELVIS",
    "VARIANT_LINKS",
    "FrameFigure",
    "Inertial",
    "JointFigure",
    "Vec3",
]
