"""The MJCF of the pinch-grasp scene: ``pinch_grasp.xml`` filled from the configs.

Contact model. MuJoCo's soft contacts are mass-scaled: a ``solref`` time constant ``tau``
sets an acceleration, so its stiffness in newtons per metre is ``m / (dmax tau)^2`` for the
contact's effective mass ``m`` (``dmax = solimp[1]``). The TacTip ``skin_solref`` gives the
skin a realistic force-indentation law against the static desk (``m`` = the tip's mass), but
the same ``solref`` against an 8 g vial would be 30 times softer. So contacts between the
object and a tip are explicit ``<pair>`` elements whose parameters follow physical rules:

* stiffness: the skin's (as on the desk) in series with a soft object's ``stiffness``, turned
  back into a time constant for the pair's effective mass ``m_tip m_obj / (m_tip + m_obj)``
  (MuJoCo's ``refsafe`` floors it at two timesteps, which matters only below about 1 g);
* ``solimp``: the skin's, or a soft object's :data:`SOFT_SOLIMP`;
* sliding friction: the geometric mean of the tip's and the object's coefficients (as in
  Box2D and others), so a slippery object is slippery against any tip;
* ``condim`` 4: torsional friction, as a contact patch resists spinning.

The desk's contacts take the other geom's ``solref`` and ``solimp``, and the larger of the two
frictions (MuJoCo's rule for geoms of equal priority): the skin on the desk is as the tactile
config says, and a soft object rests on it with the time constant its ``stiffness`` gives its
own mass (a sag of a few hundredths of a millimetre). The object's desk contact has rolling
friction (``condim`` 6, the object's third friction value, 1e-4 m: a rolling resistance of
about 1 % for the vial), so a dropped object rolls a few centimetres and stops, as a real
one does, instead of rolling on for ever. They too are explicit ``<pair>``
elements (the world's dynamic contacts with the tips and the object are excluded), which
every supported MuJoCo version reads the same way; MuJoCo 4.0 took a vanishing ``solmix`` on
the desk for this, which 4.1 no longer accepts.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from string import Template

import mujoco
import numpy as np

from tactile_lfd.sim.knock_off import PARK
from tactile_lfd.sim.objects import ObjectSpec
from tactile_lfd.sim.rotations import rotvec_to_quat
from tactile_lfd.sim.schema import RobotConfig
from tactile_lfd.tactile import mjcf
from tactile_lfd.tactile.schema import TactipConfig

TEMPLATE = Path(__file__).with_name("pinch_grasp.xml")
SIDES = ("left", "right")
RIGID_SOLREF = (0.005, 1.0)
RIGID_SOLIMP = (0.9, 0.95, 0.001, 0.5, 2.0)
SOFT_SOLIMP = (0.8, 0.95, 0.008, 0.5, 2.0)
MUJOCO_DEFAULT_SOLREF = "0.02 1"
MUJOCO_DEFAULT_SOLIMP = "0.9 0.95 0.001 0.5 2"
MUJOCO_DEFAULT_FRICTION = "1 0.005 0.0001"
KNOCKER_RADIUS = 0.004
"""The knock-off rod's radius (m, :mod:`tactile_lfd.sim.knock_off`); it is 5 cm long."""
KNOCKER_HALF_LENGTH = 0.025
"""Half the length of the rod's cylinder (m), between its capsule's caps."""
KNOCKER_FRICTION = 0.3


def prefix(side: str) -> str:
    """The name prefix of a side's sensor geoms and sensor, e.g. ``left_``."""
    return f"{side}_"


@dataclass(frozen=True)
class SceneSpec:
    """Everything the scene's MJCF depends on.

    Attributes:
        obj: The object on the table.
        tactile: Both TacTips' config.
        robot: The end-effector drive and home pose.
        timestep: Physics timestep, seconds.
        table_friction: Sliding friction of the desk.
        impratio: MuJoCo's ratio of frictional to normal constraint stiffness; high values
            stop the slow creep of soft contacts under a sustained tangential load (a held
            object sliding out of the pinch).
    """

    obj: ObjectSpec
    tactile: TactipConfig
    robot: RobotConfig
    timestep: float
    table_friction: float = 1.0
    impratio: float = 100.0


def _floats(values: object) -> str:
    return " ".join(f"{v:.8g}" for v in np.asarray(values, dtype=float).ravel())


def _values(text: str) -> list[float]:
    return [float(v) for v in text.split()]


def stiffness(mass: float, solref: tuple[float, ...] | list[float], dmax: float) -> float:
    """Stiffness (N/m) of a contact of effective ``mass`` with time constant ``solref[0]``."""
    return mass / (dmax * solref[0]) ** 2


def time_constant(mass: float, stiffness_n_per_m: float, dmax: float) -> float:
    """The ``solref`` time constant giving ``mass`` a contact of that stiffness (N/m)."""
    return float(np.sqrt(mass / stiffness_n_per_m) / dmax)


def object_contact(obj: ObjectSpec) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """The object geom's own ``solref`` and ``solimp`` (its contacts with the desk)."""
    if not obj.soft:
        return RIGID_SOLREF, RIGID_SOLIMP
    return (time_constant(obj.mass, obj.stiffness, SOFT_SOLIMP[1]), 1.0), SOFT_SOLIMP


def _body_mass(geoms_xml: str, asset_xml: str) -> float:
    """Mass of a body made of ``geoms_xml``, as MuJoCo's compiler computes it (kg)."""
    model = mujoco.MjModel.from_xml_string(
        f"<mujoco><asset>{asset_xml}</asset><worldbody><body><freejoint/>{geoms_xml}"
        "</body></worldbody></mujoco>"
    )
    return float(model.body_mass[1])


def _colliding_geoms(geoms_xml: str) -> list[ET.Element]:
    """The geoms of ``geoms_xml`` that take part in collisions."""
    geoms = ET.fromstring(f"<body>{geoms_xml}</body>").iter("geom")
    return [g for g in geoms if not (g.get("contype") == "0" and g.get("conaffinity") == "0")]


def _tip_object_pairs(geoms_xml: str, tip_mass: float, obj: ObjectSpec) -> list[str]:
    """One ``<pair>`` per colliding geom of a tip, against the object (module docstring)."""
    reduced_mass = tip_mass * obj.mass / (tip_mass + obj.mass)
    pairs = []
    for geom in _colliding_geoms(geoms_xml):
        name = geom.get("name")
        friction = _values(geom.get("friction", MUJOCO_DEFAULT_FRICTION))
        solref = _values(geom.get("solref", MUJOCO_DEFAULT_SOLREF))
        solimp = _values(geom.get("solimp", MUJOCO_DEFAULT_SOLIMP))
        compliance = 1.0 / stiffness(tip_mass, solref, solimp[1])
        if obj.soft:
            compliance += 1.0 / obj.stiffness
            solimp = list(SOFT_SOLIMP)
        tau = time_constant(reduced_mass, 1.0 / compliance, solimp[1])
        sliding = np.sqrt(friction[0] * obj.friction)
        pairs.append(
            f'<pair name="{name}_object" geom1="{name}" geom2="object" condim="4" '
            f'friction="{_floats([sliding, sliding, friction[1], friction[2], friction[2]])}" '
            f'solref="{_floats([tau, solref[1]])}" solimp="{_floats(solimp)}"/>'
        )
    return pairs


def _desk_pairs(geoms_xml: str, table_friction: float) -> list[str]:
    """One ``<pair>`` per colliding geom of ``geoms_xml``, against the desk (module docstring).

    The pair has the geom's ``solref`` and ``solimp``, the larger of the two frictions per
    component and the larger ``condim`` (the desk's is MuJoCo's default, 3).
    """
    desk = np.array([table_friction, *_values(MUJOCO_DEFAULT_FRICTION)[1:]])
    pairs = []
    for geom in _colliding_geoms(geoms_xml):
        name = geom.get("name")
        friction = np.maximum(desk, _values(geom.get("friction", MUJOCO_DEFAULT_FRICTION)))
        condim = max(3, int(geom.get("condim", 3)))
        pairs.append(
            f'<pair name="table_{name}" geom1="table" geom2="{name}" condim="{condim}" '
            f'friction="{_floats(friction[[0, 0, 1, 2, 2]])}" '
            f'solref="{geom.get("solref", MUJOCO_DEFAULT_SOLREF)}" '
            f'solimp="{geom.get("solimp", MUJOCO_DEFAULT_SOLIMP)}"/>'
        )
    return pairs


def _object_geom(spec: ObjectSpec, solref: tuple[float, ...], solimp: tuple[float, ...]) -> str:
    """The object's contact attributes as a ``<geom>`` element, for :func:`_desk_pairs`."""
    return (
        f'<geom name="object" friction="{spec.friction:.6g} 0.005 0.0001" condim="6" '
        f'solref="{_floats(solref)}" solimp="{_floats(solimp)}"/>'
    )


def _knocker_pair() -> str:
    """The knock-off rod's only contact: with the object (rigid, a smooth hand)."""
    friction = _floats([KNOCKER_FRICTION, KNOCKER_FRICTION, 0.005, 0.0001, 0.0001])
    return (
        f'<pair name="knocker_object" geom1="knocker" geom2="object" condim="3" '
        f'friction="{friction}" solref="{_floats(RIGID_SOLREF)}" solimp="{_floats(RIGID_SOLIMP)}"/>'
    )


def scene_xml(spec: SceneSpec) -> str:
    """The scene's MJCF text.

    Args:
        spec: What to build.

    Returns:
        A complete ``<mujoco>`` model; the object starts at its nominal pose (centre at
        ``(0, 0, radius)``, axis along y) and the end-effectors at ``robot.home_pose``.
    """
    home = np.asarray(spec.robot.home_pose, dtype=float)
    if home.shape != (12,):
        raise ValueError(f"robot.home_pose needs 12 values, got {home.size}")
    object_solref, object_solimp = object_contact(spec.obj)
    values: dict[str, str] = {
        "timestep": f"{spec.timestep:.10g}",
        "impratio": f"{spec.impratio:.6g}",
        "table_friction": f"{spec.table_friction:.6g}",
        "object_radius": f"{spec.obj.radius:.8g}",
        "object_half_length": f"{spec.obj.length / 2:.8g}",
        "object_mass": f"{spec.obj.mass:.8g}",
        "object_rgba": _floats(spec.obj.rgba),
        "object_friction": f"{spec.obj.friction:.6g}",
        "object_solref": _floats(object_solref),
        "object_solimp": _floats(object_solimp),
        "weld_solref": _floats(spec.robot.weld_solref),
        "weld_solimp": _floats(spec.robot.weld_solimp),
        "tactile_assets": "\n".join(mjcf.tactip_asset(prefix(s), spec.tactile) for s in SIDES),
        "tactile_sensors": "\n".join(mjcf.tactip_sensor(prefix(s)) for s in SIDES),
        "knocker_park": _floats(PARK),
        "knocker_radius": f"{KNOCKER_RADIUS:.8g}",
        "knocker_half_length": f"{KNOCKER_HALF_LENGTH:.8g}",
    }
    pairs = _desk_pairs(_object_geom(spec.obj, object_solref, object_solimp), spec.table_friction)
    pairs.append(_knocker_pair())
    for i, side in enumerate(SIDES):
        geoms = mjcf.tactip_geoms(prefix(side), spec.tactile)
        tip_mass = _body_mass(geoms, mjcf.tactip_asset(prefix(side), spec.tactile))
        values[f"{side}_geoms"] = geoms
        values[f"{side}_pos"] = _floats(home[6 * i : 6 * i + 3])
        values[f"{side}_quat"] = _floats(rotvec_to_quat(home[6 * i + 3 : 6 * i + 6]))
        pairs += _desk_pairs(geoms, spec.table_friction)
        pairs += _tip_object_pairs(geoms, tip_mass, spec.obj)
    values["contact_pairs"] = "\n".join(pairs)
    return Template(TEMPLATE.read_text()).substitute(values)
