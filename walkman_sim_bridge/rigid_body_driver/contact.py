"""Penalty contacts of the rigid-body driver: contact points, the force law, the F/T wrenches.

Contact points: the four corners of each sole rectangle (`walkman_description.sole_rectangle`),
and spheres at the knees and the pelvis (so a robot collapsing in damping mode lands on them),
against the ground height (`ground.py`). Below it a point gets a spring-damper normal force
f_n = max(0, k_n d − c_n ḋ) and a tangential spring-damper anchored where it touched down, clamped
to the Coulomb cone |f_t| ≤ μ f_n (the anchor slides with the corner when it slips).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin

import walkman_description
from walkman_locomotion.exceptions import ConfigError
from walkman_msgs_py import frames
from walkman_msgs_py.records import LEFT, RIGHT
from walkman_sim_bridge.rigid_body_driver.ground import GroundBox, ground_height

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


@dataclass(frozen=True)
class ContactConfig:
    """Penalty contact and joint-limit parameters (per sole corner).

    Attributes:
        stiffness: normal spring [N/m].  damping: normal damper [N s/m].
        tangential_stiffness: stick spring [N/m].  tangential_damping: [N s/m].
        limit_stiffness: joint-limit spring [N m/rad].  limit_damping: [N m s/rad].
    """

    stiffness: float = 2.0e5  # [N/m]
    damping: float = 2.0e3  # [N s/m]
    tangential_stiffness: float = 2.0e5  # [N/m]
    tangential_damping: float = 2.0e3  # [N s/m]
    limit_stiffness: float = 1.0e4  # [N m/rad]
    limit_damping: float = 50.0  # [N m s/rad]

    def __post_init__(self) -> None:  # noqa: D105
        for name, value in vars(self).items():
            if not (np.isfinite(value) and value >= 0.0):
                raise ConfigError(f"contact.{name} = {value}, expected a finite number >= 0")


BODY_POINTS = (("LKneeSag", 0.06), ("RKneeSag", 0.06), (frames.BASE, 0.12))
"""Frames that touch the ground as spheres (name, radius [m]) when the robot goes down."""


@dataclass(frozen=True)
class ContactPoints:
    """Points rigidly attached to a frame that push on the ground.

    Attributes:
        frame: Pinocchio frame id.
        offsets: (k, 3) point positions in the frame [m].
        radius: contact when the point is closer than this to the ground [m] (0: the point itself).
    """

    frame: int
    offsets: np.ndarray
    radius: float


def _skew_stack(r: np.ndarray) -> np.ndarray:
    """(k, 3) -> (k, 3, 3) cross-product matrices."""
    s = np.zeros((len(r), 3, 3))
    s[:, 0, 1], s[:, 0, 2], s[:, 1, 2] = -r[:, 2], r[:, 1], -r[:, 0]
    s[:, 1, 0], s[:, 2, 0], s[:, 2, 1] = r[:, 2], -r[:, 1], r[:, 0]
    return s


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross product of (k, 3) arrays (np.cross is slow on small arrays)."""
    c = np.empty(np.broadcast_shapes(a.shape, b.shape))
    c[:, 0] = a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1]
    c[:, 1] = a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2]
    c[:, 2] = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    return c


def contact_points(model: pin.Model, frame: dict[str, int], foot_size: Any) -> list[ContactPoints]:
    """The robot's contact point sets: left sole corners, right sole corners, then `BODY_POINTS`.

    Args:
        model: the Pinocchio model (body points whose frame it lacks are left out).
        frame: frame name -> Pinocchio frame id, with the soles (`frames.SOLES`).
        foot_size: the sole size of `walkman_description.sole_rectangle`.
    """
    # the sole corners (measured by the F/T sensors), then the knees and the pelvis, so that a
    # robot collapsing in damping mode lands instead of sinking
    points: list[ContactPoints] = []
    for side in ("left", "right"):
        x0, x1, y0, y1 = walkman_description.sole_rectangle(side, foot_size)
        corners = np.array([[x0, y0, 0.0], [x1, y0, 0.0], [x1, y1, 0.0], [x0, y1, 0.0]])
        points.append(ContactPoints(frame[frames.SOLES[len(points)]], corners, 0.0))
    for name, radius in BODY_POINTS:
        if model.existFrame(name):
            points.append(ContactPoints(model.getFrameId(name), np.zeros((1, 3)), radius))
    return points


class PenaltyContacts:
    """The robot's contact points, their tangential anchors and the ground they push on.

    Every point of every set is handled in one batch (per-set calls would cost numpy calls per
    point set).

    Attributes:
        points: the contact point sets (`contact_points`): sets 0, 1 are the left, right soles.
        boxes: the terrain boxes under the points (`ground.ground_boxes`).
        anchor: (k, 2) tangential spring anchors [m], world x y, of all k points (NaN: free).
    """

    points: list[ContactPoints]
    boxes: list[GroundBox]
    anchor: np.ndarray

    def __init__(self, points: list[ContactPoints], boxes: list[GroundBox]) -> None:
        """Batch the point sets `points` on the ground of `boxes`."""
        pt_set = np.concatenate([np.full(len(s.offsets), i) for i, s in enumerate(points)])
        self._pt_set = pt_set
        self._pt_offsets = np.vstack([s.offsets for s in points])
        self._pt_radius = np.concatenate([np.full(len(s.offsets), s.radius) for s in points])
        self.points = points
        self.boxes = boxes
        self.anchor = np.full((len(pt_set), 2), np.nan)

    def ground_height(self, p: np.ndarray) -> np.ndarray:
        """Ground height [m] under each point of p (k, 3): the floor, or the top of a box."""
        return ground_height(self.boxes, p)

    def forces(
        self, cc: ContactConfig, friction: float, model: pin.Model, data: Any, v: np.ndarray
    ) -> tuple[np.ndarray, ...] | None:
        """Penalty forces of the contact points that push (module docstring), or None.

        Args:
            cc: the contact parameters.
            friction: Coulomb friction coefficient μ [-].
            model: the Pinocchio model.
            data: its data, with frame placements and Jacobians at the current configuration.
            v: (nv,) Pinocchio velocity.

        Returns:
            (set (k,) the point's set index, J (k, 3, nv) point Jacobians, f (k, 3) forces [N] in
            world, k_c (k, 3) stiffness, d_c (k, 3) damping per axis, p (k, 3) point positions,
            vel (k, 3) point velocities).
        """
        anchor = self.anchor
        placements = [data.oMf[s.frame] for s in self.points]
        R = np.array([T.rotation for T in placements])[self._pt_set]
        r = np.einsum("kij,kj->ki", R, self._pt_offsets)  # offsets, world axes
        p = np.array([T.translation for T in placements])[self._pt_set] + r
        depth = self.ground_height(p) + self._pt_radius - p[:, 2]
        touching = depth > 0.0
        anchor[~touching] = np.nan
        if not touching.any():
            return None
        idx = np.flatnonzero(touching)
        sets = self._pt_set[idx]
        frame_jacobians = {
            i: pin.getFrameJacobian(model, data, self.points[i].frame, LWA)
            for i in set(sets.tolist())
        }
        J6p = np.array([frame_jacobians[i] for i in sets.tolist()])  # (k, 6, nv)
        J = J6p[:, :3] - np.matmul(_skew_stack(r[idx]), J6p[:, 3:])
        vel = np.einsum("kin,n->ki", J, v)
        fn = cc.stiffness * depth[idx] - cc.damping * vel[:, 2]
        pushing = fn > 0.0
        anchor[idx[~pushing]] = np.nan
        if not pushing.any():
            return None
        idx, J, vel, fn, p = idx[pushing], J[pushing], vel[pushing], fn[pushing], p[idx[pushing]]
        fresh = np.isnan(anchor[idx, 0])
        anchor[idx[fresh]] = p[fresh, :2]
        ft = (
            -cc.tangential_stiffness * (p[:, :2] - anchor[idx]) - cc.tangential_damping * vel[:, :2]
        )
        limit = friction * fn
        norm = np.hypot(ft[:, 0], ft[:, 1])
        slip = norm > limit
        if slip.any():  # Coulomb: the force is clamped, the anchor follows, no tangential stiffness
            ft[slip] *= (limit[slip] / norm[slip])[:, None]
            anchor[idx[slip]] = p[slip, :2] + ft[slip] / cc.tangential_stiffness
        stick = np.where(slip, 0.0, 1.0)
        k_c = np.empty((len(idx), 3))
        d_c = np.empty((len(idx), 3))
        k_c[:, 0] = k_c[:, 1] = cc.tangential_stiffness * stick
        k_c[:, 2] = cc.stiffness
        d_c[:, 0] = d_c[:, 1] = cc.tangential_damping * stick
        d_c[:, 2] = cc.damping
        f = np.empty((len(idx), 3))
        f[:, :2], f[:, 2] = ft, fn
        return self._pt_set[idx], J, f, k_c, d_c, p, vel


def foot_wrenches(
    contacts: tuple[np.ndarray, ...],
    Jr: np.ndarray,
    v_new: np.ndarray,
    dv: np.ndarray,
    dt: float,
    origins: list[Any],
    ft: np.ndarray,
) -> None:
    """The F/T sensors' wrenches of a linearly implicit step, written into `ft`.

    The effective contact forces of the update (explicit value + its linear correction) of the
    sole points, as wrenches of the ground on each foot at the sensor origin, in the sensor frame.

    Args:
        contacts: `PenaltyContacts.forces` at the start of the step (not None).
        Jr: (3k, nv) the point Jacobians stacked.
        v_new: (nv,) velocity after the step.
        dv: (nv,) its change over the step.
        dt: the step [s].
        origins: placements (SE3) of the left and right F/T sensor frames.
        ft: (2, 6) force then torque [N, N m] per side, zeros on entry; filled where in contact.
    """
    sets, _, f, k_c, d_c, p, _ = contacts
    f_eff = f - k_c * (dt * (Jr @ v_new)).reshape(-1, 3) - d_c * (Jr @ dv).reshape(-1, 3)
    f_eff[:, 2] = np.maximum(f_eff[:, 2], 0.0)
    foot = sets <= RIGHT  # the sole sets; the knees and the pelvis have no sensor
    sets, f_eff, p = sets[foot], f_eff[foot], p[foot]
    moments = _cross(p - np.array([o.translation for o in origins])[sets], f_eff)
    for side in (LEFT, RIGHT):
        on = sets == side
        if on.any():
            R = origins[side].rotation
            ft[side, :3] = R.T @ f_eff[on].sum(axis=0)
            ft[side, 3:] = R.T @ moments[on].sum(axis=0)
