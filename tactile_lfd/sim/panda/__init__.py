"""``robot=panda``: two Franka Panda arms under Cartesian impedance control (``docs/ROBOT.md``).

``spec`` (Franka's published kinematics, limits and inertias), ``mjcf`` (the arms' scene
around the floating rig's TacTips), ``controller`` (the impedance controller, the home
pose's inverse kinematics, the faults that end an episode, the stability check).
:func:`build_arms` makes the physics of a scene with the arms.
"""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np

from tactile_lfd.sim.panda.controller import PandaArms, check_signs, check_stability
from tactile_lfd.sim.panda.mjcf import panda_scene_xml
from tactile_lfd.sim.schema import ArmConfig


def build_arms(floating_xml: str, robot: Any) -> Any:
    """The arms' physics for the floating rig's scene ``floating_xml``, placed at home.

    Args:
        floating_xml: :func:`tactile_lfd.sim.scene.scene_xml` of the task.
        robot: ``robot`` (:class:`~tactile_lfd.sim.schema.RobotConfig`, ``name: panda``;
            ``arm`` ``None``: :class:`~tactile_lfd.sim.schema.ArmConfig`'s defaults).

    Returns:
        A :class:`tactile_lfd.sim.physics.Physics` whose ``arms`` run the controller.

    Raises:
        ValueError: On a negative or unstable gain, or a home pose out of reach.
    """
    from tactile_lfd.sim.physics import Physics

    arm = robot.arm if robot.arm is not None else ArmConfig()
    check_signs(arm)
    physics = Physics.from_xml_string(panda_scene_xml(floating_xml, arm))
    model, data = physics.model.ptr, physics.data.ptr
    physics.arms = PandaArms(model, arm)
    home = np.asarray(robot.home_pose, dtype=float).reshape(2, 6)
    physics.place_end_effectors(home.ravel())
    mujoco.mj_forward(model, data)
    check_stability(model, data, physics.arms)
    match_desk_contacts(model, data, physics.arms)
    return physics


def match_desk_contacts(model: Any, data: Any, arms: PandaArms) -> None:
    """Keep the skin's force-indentation law on the desk as on the floating rig.

    MuJoCo's soft contacts are mass-scaled: a ``solref`` time constant ``tau`` gives a
    stiffness of ``m / (dmax tau)^2`` N/m for the contact's effective mass ``m``
    (:mod:`tactile_lfd.sim.scene`). The floating rig's desk pairs are tuned for the bare
    tip's mass; on an arm the tip's effective mass along the desk's normal is the arm's
    (``1 / (J_z M^-1 J_z^T)`` at home, about ten times more), so each tip's desk pairs get
    ``tau`` times ``sqrt(m_arm / m_tip)``: the same N/m at the home posture.
    """
    full = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, full)
    inverse = np.linalg.inv(full)
    jacp = np.zeros((3, model.nv))
    for body in arms.bodies:
        mujoco.mj_jacBody(model, data, jacp, None, body)
        effective = 1.0 / float(jacp[2] @ inverse @ jacp[2])
        ratio = np.sqrt(effective / float(model.body_mass[body]))
        table = model.geom("table").id
        for i in range(model.npair):
            if model.pair_geom1[i] == table and model.geom_bodyid[model.pair_geom2[i]] == body:
                model.pair_solref[i][0] *= ratio


__all__ = ["PandaArms", "build_arms", "check_signs", "check_stability"]
