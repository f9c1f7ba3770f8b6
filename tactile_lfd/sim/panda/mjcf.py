"""The MJCF of ``robot=panda``: two Panda arms built from :mod:`.spec`, TacTips on the flanges.

:func:`panda_scene_xml` takes the floating rig's scene (:func:`tactile_lfd.sim.scene.scene_xml`,
unchanged) and turns it into the arms' scene: each ``{side}_ee`` body (the TacTip, its
geoms, contact pairs and sensor untouched) loses its free joint and becomes a child of its
arm's link 7, on a bracket at ``robot.arm.tip_mount`` in the flange frame, its axis at right
angles to the flange's (:data:`MOUNT_QUATS`: the arm reaches down to the desk, as a Panda
picks, and holds the tip level); the soft welds go; the
``{side}_target`` mocap bodies stay, as the impedance controller's setpoints
(:mod:`.controller`). The arms face each other across the table: the left base at
``(-base_distance, 0, base_height)`` looking along +x, the right one at ``+base_distance``
turned by pi about z.

Each link is a body in its DH frame with a hinge joint (FCI range, armature), the published
inertial parameters and one collision capsule (:data:`.spec.CAPSULES`) that touches only
the table and the object (explicit ``<pair>`` elements, as every contact of the scene); a
torque motor per joint with FCI's torque limit as its ``ctrlrange``.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

import mujoco
import numpy as np

from tactile_lfd.sim.panda import spec
from tactile_lfd.sim.rotations import quat_multiply
from tactile_lfd.sim.scene import RIGID_SOLIMP, RIGID_SOLREF, SIDES

BASE_YAW = {"left": 0.0, "right": np.pi}
"""Each arm's base yaw in the world: both look towards the table's centre."""
BRACKET_RADIUS = 0.012


def _floats(values: object) -> str:
    return " ".join(f"{v:.8g}" for v in np.asarray(values, dtype=float).ravel())


def base_pose(side: str, base_distance: float, base_height: float) -> tuple[np.ndarray, np.ndarray]:
    """An arm base's world position ``(3,)`` and quaternion ``(4,)`` (wxyz)."""
    yaw = BASE_YAW[side]
    x = -base_distance if side == "left" else base_distance
    return np.array([x, 0.0, base_height]), np.array([np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)])


def link_geoms(side: str) -> list[str]:
    """Names of one arm's colliding geoms (links 1..7 and the TacTip's bracket)."""
    return [f"{side}_link{i}" for i in range(1, 8)] + [f"{side}_bracket"]


def _link(side: str, index: int, parent: ET.Element) -> ET.Element:
    """Link ``index`` (1..7) as a child of ``parent``."""
    a, d, alpha = spec.DH[index - 1]
    position, quat = spec.link_placement(a, d, alpha)
    body = ET.SubElement(parent, "body", name=f"{side}_link{index}", pos=_floats(position),
                         quat=_floats(quat))
    inertial = spec.LINKS[index - 1]
    ET.SubElement(body, "inertial", pos=_floats(inertial.com), mass=f"{inertial.mass:.8g}",
                  fullinertia=_floats(inertial.inertia))
    ET.SubElement(body, "joint", name=f"{side}_joint{index}", type="hinge", axis="0 0 1",
                  range=_floats([spec.Q_MIN[index - 1], spec.Q_MAX[index - 1]]),
                  armature=f"{spec.ARMATURE:g}")
    fromto, radius = spec.CAPSULES[index - 1]
    ET.SubElement(body, "geom", name=f"{side}_link{index}", type="capsule",
                  fromto=_floats(fromto), size=f"{radius:g}", contype="0", conaffinity="0",
                  mass="0", rgba="0.92 0.92 0.92 1")
    return body


def _arm(side: str, worldbody: ET.Element, tip: ET.Element, arm: object) -> None:
    """One arm, with the TacTip body ``tip`` on its flange."""
    position, quat = base_pose(side, arm.base_distance, arm.base_height)
    base = ET.SubElement(worldbody, "body", name=f"{side}_link0", pos=_floats(position),
                         quat=_floats(quat))
    ET.SubElement(base, "geom", name=f"{side}_link0", type="cylinder",
                  size=f"{spec.BASE_RADIUS:g} {spec.BASE_HEIGHT / 2:g}",
                  pos=f"0 0 {spec.BASE_HEIGHT / 2:g}", contype="0", conaffinity="0",
                  rgba="0.92 0.92 0.92 1")
    parent = base
    for index in range(1, 8):
        parent = _link(side, index, parent)
    flange = np.array([0.0, 0.0, spec.DH[-1][1]])
    offset, quat = tip_mount(side, arm.tip_mount, arm.tip_pitch_deg)
    mount = flange + offset
    axis = np.zeros(3)
    mujoco.mju_rotVecQuat(axis, np.array([0.0, 0.0, 1.0]), quat)
    back = mount - tip_back(tip) * axis  # the housing's back, on the bracket
    ET.SubElement(parent, "site", name=f"{side}_flange", pos=_floats(flange), size="0.005",
                  group="3")
    ET.SubElement(parent, "geom", name=f"{side}_bracket", type="capsule",
                  fromto=_floats(np.concatenate([flange, back])), size=f"{BRACKET_RADIUS:g}",
                  mass=f"{spec.BRACKET_MASS:g}", contype="0", conaffinity="0",
                  rgba="0.3 0.3 0.32 1")
    tip.attrib.pop("gravcomp", None)
    tip.set("pos", _floats(mount))
    tip.set("quat", _floats(quat))
    for joint in tip.findall("freejoint"):
        tip.remove(joint)
    parent.append(tip)


MOUNT_QUATS = {
    "left": np.array([0.0, np.sqrt(0.5), 0.0, np.sqrt(0.5)]),
    "right": np.array([np.sqrt(0.5), 0.0, np.sqrt(0.5), 0.0]),
}
"""The sensor frames' orientation in the flange frames (wxyz): the TacTip's axis (sensor z)
along the flange's x, so a flange pointing down holds it level; the left sensor's x along
the flange's z, the right one's against it (their x axes point down and up at home)."""


def tip_mount(side: str, mount: list[float], pitch_deg: float) -> tuple[np.ndarray, np.ndarray]:
    """A side's sensor frame in its flange's: position ``(3,)`` and quaternion ``(4,)``.

    The position is ``robot.arm.tip_mount``; the orientation :data:`MOUNT_QUATS`', turned by
    ``robot.arm.tip_pitch_deg`` about the flange's y (the left sensor's y is the flange's
    -y, the right one's its +y): in each arm's base frame the two rigs are then alike.
    """
    pitch = np.deg2rad(pitch_deg if side == "left" else -pitch_deg)
    turn = np.array([np.cos(pitch / 2), 0.0, np.sin(pitch / 2), 0.0])
    return np.asarray(mount, dtype=float), quat_multiply(MOUNT_QUATS[side], turn)


def tip_back(tip: ET.Element) -> float:
    """How far behind the sensor frame's origin the TacTip's housing ends (m, along -z)."""
    housing = next(g for g in tip.iter("geom") if g.get("name", "").endswith("housing"))
    half = float(housing.get("size").split()[1])
    return -float(housing.get("pos").split()[2]) + half


def _pairs(side: str) -> list[ET.Element]:
    """The arm's contacts: each link's capsule and the bracket with the table and the object."""
    attrs = {"condim": "3", "solref": _floats(RIGID_SOLREF), "solimp": _floats(RIGID_SOLIMP)}
    return [
        ET.Element("pair", name=f"{other}_{geom}", geom1=geom, geom2=other, **attrs)
        for geom in link_geoms(side)
        for other in ("table", "object")
    ]


def panda_scene_xml(floating_xml: str, arm: object) -> str:
    """The arms' scene from the floating rig's (module docstring).

    Args:
        floating_xml: :func:`tactile_lfd.sim.scene.scene_xml` of the same spec.
        arm: ``robot.arm`` (:class:`tactile_lfd.sim.schema.ArmConfig`).

    Returns:
        The MJCF text.
    """
    root = ET.fromstring(floating_xml)
    worldbody = root.find("worldbody")
    for side in SIDES:
        tip = worldbody.find(f"body[@name='{side}_ee']")
        worldbody.remove(tip)
        _arm(side, worldbody, tip, arm)
    root.remove(root.find("equality"))
    contact = root.find("contact")
    for side in SIDES:
        contact.extend(_pairs(side))
    actuator = ET.SubElement(root, "actuator")
    for side in SIDES:
        for index in range(1, 8):
            limit = spec.TAU_MAX[index - 1]
            ET.SubElement(actuator, "motor", name=f"{side}_joint{index}",
                          joint=f"{side}_joint{index}", ctrlrange=_floats([-limit, limit]))
    return ET.tostring(root, encoding="unicode")
