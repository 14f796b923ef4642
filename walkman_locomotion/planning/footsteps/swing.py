"""Swing-foot trajectories from lift-off to touch-down.

Horizontal position and yaw: quintics with zero velocity and acceleration at touch-down (and at
lift-off, unless retargeted in flight, when they start from the current state), over the first
`xy_fraction` of the swing (1: all of it; less: the sole is over its foothold before the end and
comes down vertically, so that an early touch-down on a step lands where planned). Height: a
degree-6 polynomial with zero velocity and acceleration at both ends and the apex `swing_height`
above the higher end point at mid-swing.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from walkman_locomotion.planning.footsteps.contact_schedule import FootPose
from walkman_locomotion.planning.polynomials import apex_sextic, evaluate, quintic


@dataclass(frozen=True)
class FootTrajectoryPoint:
    """Sole pose and its derivatives at one instant, in the plan's frame.

    Attributes:
        position: [m] (3,).  yaw: [rad].
        velocity: [m/s] (3,).  yaw_rate: [rad/s].
        acceleration: [m/s^2] (3,).  yaw_acceleration: [rad/s^2].
    """

    position: np.ndarray
    yaw: float
    velocity: np.ndarray
    yaw_rate: float
    acceleration: np.ndarray
    yaw_acceleration: float

    @classmethod
    def still(cls, pose: FootPose) -> FootTrajectoryPoint:
        """A sole at rest at `pose`."""
        return cls(
            np.asarray(pose.position, dtype=float),
            float(pose.yaw),
            np.zeros(3),
            0.0,
            np.zeros(3),
            0.0,
        )

    @property
    def pose(self) -> FootPose:
        """The pose part."""
        return FootPose(self.position, self.yaw)


@dataclass(frozen=True)
class SwingTrajectory:
    """A swing of duration t_end - t_start.

    Attributes:
        t_start, t_end: lift-off and touch-down [s].
        start, end: lift-off and touch-down poses.
        height: apex above the higher end point [m].
        xy_yaw: quintic coefficients of (x, y, yaw) in τ = t - t_xy, (6, 3).
        t_xy: time origin of xy_yaw [s] (t_start, or the retarget time).
        z: sextic coefficients of z in τ = t - t_start, (7,).
        t_xy_end: when the horizontal motion ends [s] (<= t_end).
    """

    t_start: float
    t_end: float
    start: FootPose
    end: FootPose
    height: float
    xy_yaw: np.ndarray
    t_xy: float
    z: np.ndarray
    t_xy_end: float

    @classmethod
    def plan(
        cls,
        start: FootPose,
        end: FootPose,
        t_start: float,
        t_end: float,
        height: float,
        xy_fraction: float = 1.0,
    ) -> SwingTrajectory:
        """Plan a swing at rest at both ends.

        Args:
            start: lift-off sole pose.
            end: touch-down sole pose.
            t_start: lift-off time [s].
            t_end: touch-down time [s], > t_start.
            height: apex clearance [m], >= 0.
            xy_fraction: share of the swing the horizontal motion and yaw take, (0, 1].
        """
        t_xy_end = t_start + xy_fraction * (t_end - t_start)
        D = t_xy_end - t_start
        yaw_end = start.yaw + (end.yaw - start.yaw + np.pi) % (2.0 * np.pi) - np.pi
        a = np.array([start.position[0], start.position[1], start.yaw])
        b = np.array([end.position[0], end.position[1], yaw_end])
        xy_yaw = quintic(
            np.stack([a, np.zeros(3), np.zeros(3)]), np.stack([b, np.zeros(3), np.zeros(3)]), D
        )
        z0, z1 = float(start.position[2]), float(end.position[2])
        z = apex_sextic(z0, z1, max(z0, z1) + height, t_end - t_start)
        return cls(t_start, t_end, start, end, height, xy_yaw, t_start, z, t_xy_end)

    def retarget(self, end: FootPose, t: float) -> SwingTrajectory:
        """The same swing landing at `end` (horizontally and in yaw), continuous at t.

        Height keeps its profile (and the original touch-down height).

        Args:
            end: new touch-down pose (its z is ignored).
            t: retarget time [s], t_start <= t < t_end (later: no time left, the swing as is).
        """
        if t >= self.t_end - 1e-3:  # e.g. a late touch-down waiting for its contact
            return self
        now = self.sample(t)
        # the horizontal motion's end, unless (nearly) reached: then the rest of the swing
        t_xy_end = self.t_xy_end if self.t_xy_end - t > 0.05 else self.t_end
        D = t_xy_end - t
        yaw_end = now.yaw + (end.yaw - now.yaw + np.pi) % (2.0 * np.pi) - np.pi
        start = np.array(
            [
                [now.position[0], now.position[1], now.yaw],
                [now.velocity[0], now.velocity[1], now.yaw_rate],
                [now.acceleration[0], now.acceleration[1], now.yaw_acceleration],
            ]
        )
        goal = np.stack(
            [np.array([end.position[0], end.position[1], yaw_end]), np.zeros(3), np.zeros(3)]
        )
        landing = FootPose(
            np.array([end.position[0], end.position[1], self.end.position[2]]), float(end.yaw)
        )
        return SwingTrajectory(
            self.t_start,
            self.t_end,
            self.start,
            landing,
            self.height,
            quintic(start, goal, D),
            t,
            self.z,
            t_xy_end,
        )

    def sample(self, t: float) -> FootTrajectoryPoint:
        """Pose, velocity and acceleration at t (clamped to [t_start, t_end])."""
        t = min(max(float(t), self.t_start), self.t_end)
        h = evaluate(self.xy_yaw, min(t, self.t_xy_end) - self.t_xy)  # (3 derivatives, x/y/yaw)
        z = evaluate(self.z, t - self.t_start)
        xyz = np.empty((3, 3))  # rows: position, velocity, acceleration
        xyz[:, :2], xyz[:, 2] = h[:, :2], z
        return FootTrajectoryPoint(
            xyz[0], float(h[0, 2]), xyz[1], float(h[1, 2]), xyz[2], float(h[2, 2])
        )


__all__ = ["FootTrajectoryPoint", "SwingTrajectory"]
