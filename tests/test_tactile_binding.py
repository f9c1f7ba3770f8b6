"""The MuJoCo binding: depths, normal force and shear read from real contacts."""

import numpy as np
import pytest
from dm_control import mujoco as dm_mujoco

from tactile_lfd.tactile import press_rig
from tactile_lfd.tactile.binding import TaxelBinding
from tactile_lfd.tactile.schema import TactipConfig
from tactile_lfd.tactile.state import TaxelState

CFG = TactipConfig()
NUM_PINS = 330


@pytest.fixture(scope="module")
def rig():
    return press_rig.PressRig(CFG, press_rig.plate(), prefix="l_")


@pytest.fixture(scope="module")
def binding(rig):
    return TaxelBinding(rig.model, "l_", NUM_PINS)


def test_no_contact_reads_rest(rig, binding):
    rig.press(-0.005)  # held 5 mm above the plate
    state = binding.read(rig.model, rig.data)
    assert not state.in_contact
    np.testing.assert_array_equal(state.depth, TaxelState.at_rest(NUM_PINS).depth)
    assert state.normal_force == 0.0 and not state.shear.any()


def test_deeper_press_reads_deeper_and_harder(rig, binding):
    readings = []
    for depth in (0.001, 0.002, 0.003):
        rig.press(depth)
        readings.append(binding.read(rig.model, rig.data))
    assert all(r.in_contact for r in readings)
    assert np.all(np.diff([r.depth.max() for r in readings]) > 0)
    assert np.all(np.diff([r.normal_force for r in readings]) > 0)
    assert np.all(np.diff([np.count_nonzero(r.depth) for r in readings]) > 0)


@pytest.mark.parametrize(("tilt", "azimuth"), [(0, 0), (30, 90), (20, 225)])
def test_shear_opposes_sliding_in_sensor_frame(rig, binding, tilt, azimuth):
    velocity = np.array([0.01, 0.004, 0.0])
    rig.press(0.002, press_rig.tilted(tilt, azimuth), slide_velocity=tuple(velocity[:2]))
    state = binding.read(rig.model, rig.data)
    # Friction on the skin opposes the sensor's motion; seen in the sensor frame.
    expected = (-velocity @ rig.orientation)[:2]
    cosine = state.shear @ expected / np.linalg.norm(state.shear) / np.linalg.norm(expected)
    assert np.linalg.norm(state.shear) > 0.05
    assert cosine > 0.99


def test_missing_sensor_is_named(rig):
    with pytest.raises(KeyError, match="r_tactile"):
        TaxelBinding(rig.model, "r_", NUM_PINS)


def test_layout_mismatch_is_reported(rig):
    with pytest.raises(ValueError, match="3 x 270 pins"):
        TaxelBinding(rig.model, "l_", 270)


def test_reads_dm_control_physics(rig):
    physics = dm_mujoco.Physics.from_xml_string(rig.xml)
    binding = TaxelBinding(physics.model.ptr, "l_", NUM_PINS)
    physics.data.mocap_pos[0] = physics.data.qpos[:3] = [0.0, 0.0, CFG.radius - 0.002]
    physics.data.mocap_quat[0] = physics.data.qpos[3:7] = [0.0, 1.0, 0.0, 0.0]
    for _ in range(300):
        physics.step()
    state = binding.read(physics.model.ptr, physics.data.ptr)
    assert state.in_contact and state.depth.max() > 0.001


def test_one_pass_over_both_sensors_reads_what_each_binding_reads():
    from tactile_lfd import sim
    from tactile_lfd.sim import open_loop
    from tactile_lfd.tactile.binding import TaxelReader

    env = sim.load("pinch_grasp", seed=0, render_tactile=False, time_limit=1.6)
    open_loop.run(env)  # ends with both tips pressed on the desk and closing on the vial
    model, data = env.physics.model.ptr, env.physics.data.ptr
    bindings = tuple(sensor.binding(model) for sensor in env.task.sensors.values())
    together = TaxelReader(bindings, model).read(model, data)
    for binding, state in zip(bindings, together, strict=True):
        alone = binding.read(model, data)
        assert state.in_contact and alone.normal_force == state.normal_force
        assert alone.depth.tobytes() == state.depth.tobytes()
        assert alone.shear.tobytes() == state.shear.tobytes()
