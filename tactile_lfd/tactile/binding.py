"""Binding of a simulated TacTip to MuJoCo: ``(MjModel, MjData) -> TaxelState``.

Split from the optical model as in tacto: this module only reads the simulator. The
depths come from MuJoCo's built-in ``tactile`` sensor declared by
:func:`tactile_lfd.tactile.mjcf.tactip_sensor` (its first ``P`` values); the shear and the
normal force come from the contacts of the sensor's skin and core geoms
(:func:`mujoco.mj_contactForce`), rotated into the sensor frame.

dm_control users pass ``physics.model.ptr, physics.data.ptr``.
"""

from __future__ import annotations

import mujoco
import numpy as np

from tactile_lfd.tactile.state import TaxelState

# Geoms of one sensor (see tactile_lfd.tactile.mjcf) whose contacts load the skin.
SKIN_GEOMS = ("skin", "core")


def _require_id(model: mujoco.MjModel, obj: mujoco.mjtObj, name: str) -> int:
    index = mujoco.mj_name2id(model, obj, name)
    if index < 0:
        kind = obj.name.removeprefix("mjOBJ_").lower()
        raise KeyError(
            f"no {kind} named {name!r} in the model: build the sensor with "
            "tactile_lfd.tactile.mjcf and the same prefix"
        )
    return index


class TaxelBinding:
    """Reads one TacTip's taxel state from MuJoCo.

    Args:
        model: The compiled model holding the sensor's geoms and ``tactile`` sensor.
        prefix: The sensor's name prefix (``"l_"`` for ``l_skin``, ``l_tactile`` ...).
        num_pins: Pin count ``P`` of the layout the sensor mesh was built from.

    Raises:
        KeyError: A geom or the sensor of that prefix is missing.
        ValueError: The sensor is not a ``tactile`` sensor of ``3 P`` values.
    """

    def __init__(self, model: mujoco.MjModel, prefix: str, num_pins: int) -> None:
        sensor = _require_id(model, mujoco.mjtObj.mjOBJ_SENSOR, f"{prefix}tactile")
        if model.sensor_type[sensor] != mujoco.mjtSensor.mjSENS_TACTILE:
            raise ValueError(f"sensor {prefix}tactile is not a <tactile> sensor")
        if model.sensor_dim[sensor] != 3 * num_pins:
            raise ValueError(
                f"sensor {prefix}tactile has {model.sensor_dim[sensor]} values, expected "
                f"3 x {num_pins} pins: was the model built from another pin layout?"
            )
        self.num_pins = num_pins
        self._depth = slice(model.sensor_adr[sensor], model.sensor_adr[sensor] + num_pins)
        self._geoms = np.array(
            [_require_id(model, mujoco.mjtObj.mjOBJ_GEOM, prefix + g) for g in SKIN_GEOMS]
        )
        self._frame_geom = int(self._geoms[0])  # the skin sphere sits at the sensor frame
        self._is_skin = np.zeros(model.ngeom, dtype=bool)  # geom id -> one of this sensor's
        self._is_skin[self._geoms] = True
        self._data: mujoco.MjData | None = None  # the data of the views below
        self._depth_view = self._rotation = np.empty(0)

    def _bind(self, data: mujoco.MjData) -> None:
        """Views of ``data``'s depths ``(P,)`` and sensor rotation ``(3, 3)`` (cheaper reads)."""
        self._data = data
        self._depth_view = data.sensordata[self._depth]
        self._rotation = data.geom_xmat[self._frame_geom].reshape(3, 3)  # sensor -> world

    def read(self, model: mujoco.MjModel, data: mujoco.MjData) -> TaxelState:
        """The current taxel state (valid after ``mj_step`` / ``mj_forward``).

        Args:
            model: The model this binding was built for.
            data: Its data.

        Returns:
            A :class:`TaxelState`: depth ``(P,)`` m, shear ``(2,)`` N, normal force N.
        """
        if data is not self._data:
            self._bind(data)
        depth = self._depth_view.copy()
        if data.ncon == 0:
            return TaxelState(depth=depth, shear=np.zeros(2), normal_force=0.0)
        contacts = data.contact
        # (contact, 0 or 1) of every skin geom in a contact: rows in contact order, column 1
        # where the skin is geom2 (a body's geoms never touch each other, so one per contact)
        hits, second = np.nonzero(self._is_skin[contacts.geom])
        wrenches = np.empty((len(hits), 6))  # in each contact's frame: normal, two tangents
        for row, i in enumerate(hits.tolist()):
            mujoco.mj_contactForce(model, data, i, wrenches[row])
        tangents = contacts.frame[hits, 3:].reshape(-1, 2, 3)  # each contact's tangent axes
        forces = np.matmul(wrenches[:, None, 1:3], tangents)[:, 0]  # (k, 3) world frame
        # The contact force acts on geom2 along +frame (normal from geom1 to geom2): on the
        # skin when it is geom2, the opposite when it is geom1. Summed in contact order.
        tangential = np.zeros(3)
        for force, skin_is_second in zip(forces, second.tolist(), strict=True):
            if skin_is_second:
                tangential += force
            else:
                tangential -= force
        normal_force = 0.0
        for value in wrenches[:, 0].tolist():
            normal_force += value
        shear = (tangential @ self._rotation)[:2]
        return TaxelState(depth=depth, shear=shear, normal_force=float(normal_force))
