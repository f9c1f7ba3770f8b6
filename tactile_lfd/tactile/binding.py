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
        self._data: mujoco.MjData | None = None  # the data of the views below
        self._depth_view = self._rotation = np.empty(0)
        self._alone = TaxelReader((self,), model)

    def bind(self, data: mujoco.MjData) -> None:
        """Keep views of ``data``'s depths ``(P,)`` and sensor rotation ``(3, 3)``."""
        if data is not self._data:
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
        return self._alone.read(model, data)[0]


class TaxelReader:
    """Reads several TacTips of one model in one pass over the contacts.

    Each state is bit for bit what its own :meth:`TaxelBinding.read` gives: every sensor sums
    its contacts in contact order.

    Args:
        bindings: The sensors' bindings.
        model: Their model.
    """

    def __init__(self, bindings: tuple[TaxelBinding, ...], model: mujoco.MjModel) -> None:
        self.bindings = bindings
        self._owner = np.full(model.ngeom, -1)  # geom id -> index of its sensor, or -1
        for index, binding in enumerate(bindings):
            self._owner[binding._geoms] = index

    def read(self, model: mujoco.MjModel, data: mujoco.MjData) -> list[TaxelState]:
        """Every sensor's taxel state, in the order of ``bindings``."""
        for binding in self.bindings:
            binding.bind(data)
        depths = [binding._depth_view.copy() for binding in self.bindings]
        if data.ncon == 0:
            return [TaxelState(depth=d, shear=np.zeros(2), normal_force=0.0) for d in depths]
        contacts = data.contact
        owners = self._owner[contacts.geom]  # (ncon, 2)
        # every (contact, side) where a skin geom is: contacts in order, side 1 where the skin
        # is geom2 (a body's geoms never touch each other: one side per contact and sensor)
        hits, second = np.nonzero(owners >= 0)
        wrenches = np.empty((len(hits), 6))  # in each contact's frame: normal, two tangents
        for row, i in enumerate(hits.tolist()):
            mujoco.mj_contactForce(model, data, i, wrenches[row])
        tangents = contacts.frame[hits, 3:].reshape(-1, 2, 3)  # each contact's tangent axes
        forces = np.matmul(wrenches[:, None, 1:3], tangents)[:, 0]  # (k, 3) world frame
        tangential = [np.zeros(3) for _ in self.bindings]
        normal = [0.0 for _ in self.bindings]
        sides, owned = second.tolist(), owners[hits, second].tolist()
        rows = zip(forces, owned, sides, wrenches[:, 0].tolist(), strict=True)
        for force, owner, skin_is_second, normal_force in rows:
            # The contact force acts on geom2 along +frame (normal from geom1 to geom2): on
            # the skin when it is geom2, the opposite when it is geom1.
            if skin_is_second:
                tangential[owner] += force
            else:
                tangential[owner] -= force
            normal[owner] += normal_force
        return [
            TaxelState(depth=depth, shear=(t @ binding._rotation)[:2], normal_force=float(n))
            for binding, depth, t, n in zip(self.bindings, depths, tangential, normal, strict=True)
        ]
