"""Write the MJCF of a :class:`~walkman_description.tree.RobotTree`.

Same bodies, inertias, joint frames, limits and damping as the URDF (body names = link names),
plus what a simulator needs: a free joint ``root_joint``, one ``motor`` per joint named as the
joint (gear 1, ctrlrange = +-effort), sites for the named frames, an IMU on site ``imu_link``
(sensors ``imu_quat``, ``imu_gyro``, ``imu_accel``) and force/torque sensors on the ankle F/T
sites (``l_foot_ft_force``, ``l_foot_ft_torque``, ``r_...``: MuJoCo's interaction force between
the foot body and its parent, in the site frame). No ground: the simulator adds its terrain.
Collision: the foot boxes only (class ``collision``); visuals (class ``visual``) never collide.
Orientations are written as ``xyaxes`` (rotation matrix columns), not quaternions.
"""

import xml.etree.ElementTree as ET

import numpy as np

from walkman_description._spatial import rpy_to_matrix
from walkman_description.build_urdf import HEADER, fmt
from walkman_description.tree import ROOT_JOINT, Body, RobotTree, Shape

TIMESTEP = 0.001  # [s]
ARMATURE = 0.0  # [kg m^2] rotor inertia, 0 in both models so their mass matrices agree
IMU_SITE = "imu_link"
FT_SITES = ("l_foot_ft", "r_foot_ft")
IMU_SENSORS = {"framequat": "imu_quat", "gyro": "imu_gyro", "accelerometer": "imu_accel"}


def _orient(element: ET.Element, rpy: tuple[float, float, float]) -> None:
    if any(rpy):
        R = rpy_to_matrix(rpy)
        element.set("xyaxes", fmt(np.concatenate([R[:, 0], R[:, 1]])))


def _geom(body: ET.Element, shape: Shape, cls: str) -> None:
    geom = ET.SubElement(body, "geom", {"class": cls, "type": shape.kind, "pos": fmt(shape.pos)})
    if shape.kind == "box":
        geom.set("size", fmt(0.5 * np.asarray(shape.size)))
    elif shape.kind == "capsule":
        geom.set("size", fmt((shape.size[0], 0.5 * shape.size[1])))
    else:
        geom.set("size", fmt(shape.size[0]))
    _orient(geom, shape.rpy)


def _body(parent: ET.Element, body: Body) -> ET.Element:
    element = ET.SubElement(parent, "body", name=body.name)
    if body.joint is None:
        ET.SubElement(element, "freejoint", name=ROOT_JOINT)
    else:
        joint = body.joint
        assert joint.axis is not None and joint.limits is not None
        element.set("pos", fmt(joint.xyz))
        _orient(element, joint.rpy)
        lower, upper, _, _ = joint.limits
        ET.SubElement(
            element,
            "joint",
            name=joint.name,
            type="hinge",
            axis=fmt(joint.axis),
            range=fmt((lower, upper)),
            limited="true",
            damping=fmt(joint.damping),
            armature=fmt(ARMATURE),
        )
    inertial = body.inertial
    xx, xy, xz, yy, yz, zz = inertial.inertia
    ET.SubElement(
        element,
        "inertial",
        pos=fmt(inertial.com),
        mass=fmt(inertial.mass),
        fullinertia=fmt((xx, yy, zz, xy, xz, yz)),
    )
    for shape in body.visuals:
        _geom(element, shape, "visual")
    for shape in body.collisions:
        _geom(element, shape, "collision")
    for frame in body.frames:
        site = ET.SubElement(element, "site", name=frame.name, pos=fmt(frame.pos))
        _orient(site, frame.rpy)
    return element


def _defaults(root: ET.Element) -> None:
    default = ET.SubElement(root, "default")
    ET.SubElement(default, "joint", frictionloss="0")
    ET.SubElement(default, "site", size="0.01", group="4", rgba="1 0.5 0 1")
    visual = ET.SubElement(default, "default", {"class": "visual"})
    ET.SubElement(visual, "geom", contype="0", conaffinity="0", group="2", rgba="0.6 0.6 0.65 1")
    collision = ET.SubElement(default, "default", {"class": "collision"})
    ET.SubElement(
        collision, "geom", contype="1", conaffinity="1", group="3", condim="3", rgba="0.8 0.3 0.2 1"
    )


def _sensors(root: ET.Element) -> None:
    sensor = ET.SubElement(root, "sensor")
    ET.SubElement(
        sensor, "framequat", name=IMU_SENSORS["framequat"], objtype="site", objname=IMU_SITE
    )
    ET.SubElement(sensor, "gyro", name=IMU_SENSORS["gyro"], site=IMU_SITE)
    ET.SubElement(sensor, "accelerometer", name=IMU_SENSORS["accelerometer"], site=IMU_SITE)
    for site in FT_SITES:
        ET.SubElement(sensor, "force", name=f"{site}_force", site=site)
        ET.SubElement(sensor, "torque", name=f"{site}_torque", site=site)


def build_mjcf(tree: RobotTree, base_height: float = 0.0) -> str:
    """The MJCF text of a model tree.

    Args:
        tree: the variant's bodies (depth first; the MJCF joint order is the URDF's).
        base_height: z of ``base_link`` in ``qpos0`` [m] (e.g. the straight-leg standing height).

    Returns:
        MJCF XML text.
    """
    root = ET.Element("mujoco", model=f"walkman_{tree.variant}")
    root.append(ET.Comment(HEADER))
    ET.SubElement(root, "compiler", angle="radian", autolimits="true", inertiafromgeom="false")
    # Friction closer to Coulomb's: the elliptic cone (the pyramid is MuJoCo's approximation of
    # it) and frictional impedance 10x the normal one (`impratio`; at MuJoCo's default 1 a loaded
    # sole creeps under a tangential force far inside the friction cone).
    ET.SubElement(
        root,
        "option",
        timestep=fmt(TIMESTEP),
        integrator="implicitfast",
        gravity="0 0 -9.81",
        cone="elliptic",
        impratio="10",
    )
    _defaults(root)
    worldbody = ET.SubElement(root, "worldbody")
    elements: dict[str, ET.Element] = {}
    for body in tree.bodies:
        parent = worldbody if body.parent is None else elements[body.parent]
        elements[body.name] = _body(parent, body)
    elements[tree.bodies[0].name].set("pos", fmt((0.0, 0.0, base_height)))
    actuator = ET.SubElement(root, "actuator")
    for joint in tree.joints:
        assert joint.limits is not None
        effort = joint.limits[3]
        ET.SubElement(
            actuator,
            "motor",
            name=joint.name,
            joint=joint.name,
            gear="1",
            ctrllimited="true",
            ctrlrange=fmt((-effort, effort)),
        )
    _sensors(root)
    ET.indent(root, space="  ")
    return ET.tostring(root, encoding="unicode") + "\n"
