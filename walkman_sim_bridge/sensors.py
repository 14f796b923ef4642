"""What the simulated robot measures: encoders, the pelvis IMU, the foot F/T sensors, ground truth.

Foot F/T sensors are modelled as **ideal sole-plate sensors**: the reading is the wrench the
ground (anything touching the foot body's geoms) exerts on the foot, summed over MuJoCo's
contacts (``mj_contactForce``, rotated from each contact frame to world), taken about the sensor
site origin (`l_foot_ft` / `r_foot_ft`) and expressed in the site frame. Standing, force z > 0;
the centre of pressure on the sole plane, h below the site (h = 0.0365 m for WALK-MAN), is at
x = -(tau_y + h f_x) / f_z, y = (tau_x - h f_y) / f_z in the site frame.
It is not MuJoCo's ``force``/``torque`` sensor on the site, which measures the joint reaction
between the foot and its parent: that includes the foot's own weight and inertia (the figures put
the foot link's 3.4 kg at the sensor), so using it as a ground-wrench measurement would need
foot-mass compensation.

Timing within a control tick (see `MujocoSimulator.step`): encoders, IMU orientation and gyro
are of the current state; the accelerometer, the measured torques and the F/T wrenches are those
of the last physics step (forces and accelerations live on steps, not on states).
"""

from __future__ import annotations

import mujoco
import numpy as np

from walkman_locomotion.exceptions import ConfigError
from walkman_msgs_py import frames

_IMU_TYPES = {
    "quat": mujoco.mjtSensor.mjSENS_FRAMEQUAT,
    "gyro": mujoco.mjtSensor.mjSENS_GYRO,
    "accel": mujoco.mjtSensor.mjSENS_ACCELEROMETER,
}


def ensure_imu_sensors(spec: mujoco.MjSpec) -> None:
    """Add framequat/gyro/accelerometer sensors on site `imu_link` unless the model has them."""
    present = {(s.type, s.objname) for s in spec.sensors}
    for key, kind in _IMU_TYPES.items():
        if (kind, frames.IMU) not in present:
            spec.add_sensor(
                name=f"sim_imu_{key}",
                type=kind,
                objtype=mujoco.mjtObj.mjOBJ_SITE,
                objname=frames.IMU,
            )


def _site(model: mujoco.MjModel, name: str) -> int:
    site: int = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, name)
    if site < 0:
        raise ConfigError(
            f"the model has no site {name!r}; sites: "
            f"{[model.site(i).name for i in range(model.nsite)]}"
        )
    return site


class SensorModel:
    """Index tables from a compiled model to the readings, and the F/T computation.

    Attributes:
        imu_adr: sensordata address of (framequat (4), gyro (3), accelerometer (3)).
        ft_sites: (left, right) site ids of the F/T sensors.
        foot_of_geom: (ngeom,) 0 for the geoms of the left foot body (the one carrying `l_sole`),
            1 for the right one's, -1 for the others.
    """

    imu_adr: tuple[int, int, int]
    ft_sites: tuple[int, int]
    foot_of_geom: np.ndarray

    def __init__(self, model: mujoco.MjModel) -> None:
        """Find the IMU sensors, the F/T sites and the foot geoms of a compiled model."""
        imu_site = _site(model, frames.IMU)
        adr = {}
        for key, kind in _IMU_TYPES.items():
            for s in range(model.nsensor):
                if (
                    model.sensor_type[s] == kind
                    and model.sensor_objtype[s] == mujoco.mjtObj.mjOBJ_SITE
                    and model.sensor_objid[s] == imu_site
                ):
                    adr[key] = int(model.sensor_adr[s])
                    break
            else:
                raise ConfigError(
                    f"no {kind.name} sensor on site {frames.IMU!r} (see ensure_imu_sensors)"
                )
        ft_sites = (_site(model, frames.LEFT_FT), _site(model, frames.RIGHT_FT))
        foot_of_geom = np.full(model.ngeom, -1, dtype=int)
        for side, sole in enumerate(frames.SOLES):
            foot_body = model.site_bodyid[_site(model, sole)]
            foot_of_geom[model.geom_bodyid == foot_body] = side
        self.imu_adr = (adr["quat"], adr["gyro"], adr["accel"])
        self.ft_sites = ft_sites
        self.foot_of_geom = foot_of_geom
        self._ft_index = np.array(ft_sites)
        feet = [int(model.site_bodyid[_site(model, sole)]) for sole in frames.SOLES]
        self._foot_bodies = tuple(feet)
        self._foot_roots = tuple(int(model.body_rootid[b]) for b in feet)
        self._w6 = np.zeros(6)

    def foot_wrenches(self, model: mujoco.MjModel, data: mujoco.MjData, out: np.ndarray) -> None:
        """Ground wrenches on both feet at their sensor sites, in the site frames (the fast path).

        MuJoCo sums the contact forces on each body into ``cfrc_ext`` (``mj_rnePostConstraint``,
        run by the accelerometer): the same ``mj_contactForce`` wrenches `contact_wrenches` adds
        up in Python, plus any ``xfrc_applied`` push, which is removed here (a push on the foot
        does not go through the sole plate). Equality with `contact_wrenches` is unit-tested.

        Call after a step's constraint forces are computed (after ``mj_step2`` or ``mj_forward``)
        and before the next collision detection (``mj_step1``).

        Args:
            model: the compiled model.
            data: the simulation state.
            out: (2, 6) filled with (force [N], torque [N m]) per side (0 left, 1 right).
        """
        wrench, xfrc = data.cfrc_ext, data.xfrc_applied
        for side in (0, 1):
            body, root, site = self._foot_bodies[side], self._foot_roots[side], self.ft_sites[side]
            # cfrc_ext[body]: (torque about the subtree CoM of the root, force), world axes.
            w = wrench[body] if not xfrc[body].any() else self._without_push(data, body, root)
            mujoco.mju_transformSpatial(
                self._w6, w, 1, data.site_xpos[site], data.subtree_com[root], data.site_xmat[site]
            )
            out[side, :3] = self._w6[3:]
            out[side, 3:] = self._w6[:3]

    @staticmethod
    def _without_push(data: mujoco.MjData, body: int, root: int) -> np.ndarray:
        """cfrc_ext[body] minus the xfrc_applied push on it (applied at the body's CoM)."""
        push = data.xfrc_applied[body]
        arm = data.xipos[body] - data.subtree_com[root]
        wrench: np.ndarray = data.cfrc_ext[body] - np.concatenate(
            [push[3:] + np.cross(arm, push[:3]), push[:3]]
        )
        return wrench

    def contact_wrenches(self, model: mujoco.MjModel, data: mujoco.MjData, out: np.ndarray) -> None:
        """The reference computation of `foot_wrenches`, contact by contact (same call timing).

        For every active contact between a foot geom and a geom not of that foot:
        ``mj_contactForce`` (the wrench on geom2 in the contact frame, at the contact point),
        rotated to world, negated if the foot is geom1, summed with its moment about the site.
        """
        out[:] = 0.0
        if data.ncon == 0:
            return
        contact = data.contact
        g1 = self.foot_of_geom[contact.geom1]
        g2 = self.foot_of_geom[contact.geom2]
        sel = np.flatnonzero((g1 != g2) & (contact.efc_address >= 0))  # a foot vs. something else
        f6 = np.zeros((len(sel), 6))
        for k, i in enumerate(sel.tolist()):
            mujoco.mj_contactForce(model, data, i, f6[k])
        # Contact frame rows are (normal, tangent, tangent) in world; the normal points from geom1
        # to geom2 and f6 is the wrench on geom2: a foot that is geom1 receives its opposite.
        axes = contact.frame[sel].reshape(-1, 3, 3)
        f_world = np.einsum("kji,kj->ki", axes, f6[:, :3])
        m_world = _cross(contact.pos[sel], f_world) + np.einsum("kji,kj->ki", axes, f6[:, 3:])
        sign = (g2[sel] == _SIDE_COLUMN).astype(float) - (g1[sel] == _SIDE_COLUMN)  # (2, K)
        force = sign @ f_world
        moment = sign @ m_world - _cross(data.site_xpos[self._ft_index], force)
        R_world_site = data.site_xmat[self._ft_index].reshape(2, 3, 3)
        out[:, :3] = np.einsum("sij,si->sj", R_world_site, force)
        out[:, 3:] = np.einsum("sij,si->sj", R_world_site, moment)


_I1 = np.array([1, 2, 0])
_I2 = np.array([2, 0, 1])
_SIDE_COLUMN = np.array([[0], [1]])  # records.LEFT, records.RIGHT


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross product of (k, 3) arrays (several times cheaper than np.cross for small k)."""
    c: np.ndarray = a[:, _I1] * b[:, _I2] - a[:, _I2] * b[:, _I1]
    return c
