"""The object catalogue, its config overrides and the contact model built from it."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from tactile_lfd import sim
from tactile_lfd.sim import scene
from tactile_lfd.sim.schema import RobotConfig
from tactile_lfd.tactile.schema import TactipConfig


def test_catalogue_spans_the_papers_objects():
    assert sim.OBJECTS["vial"].diameter == pytest.approx(0.01565)
    assert len(sim.UNSEEN_OBJECTS) == 10 and "vial" not in sim.UNSEEN_OBJECTS
    unseen = [sim.OBJECTS[name] for name in sim.UNSEEN_OBJECTS]
    diameters = [o.diameter for o in unseen]
    assert min(diameters) == pytest.approx(0.0117) and max(diameters) == pytest.approx(0.0286)
    assert sum(o.soft for o in unseen) >= 2
    for key in ("length", "mass", "friction"):
        assert len({getattr(o, key) for o in unseen}) > 3, key


def test_config_node_overrides_the_entry(compose_cfg):
    cfg = compose_cfg(
        "task.object.name=marker", "task.object.mass=0.02", "task.object.stiffness=250"
    )
    obj = sim.resolve_object(cfg.task.object)
    assert (obj.name, obj.mass, obj.soft) == ("marker", 0.02, True)
    assert obj.diameter == sim.OBJECTS["marker"].diameter
    custom = sim.resolve_object({"name": "vial", "diameter": 0.02, "length": 0.05})
    assert (custom.diameter, custom.length, custom.mass) == (0.02, 0.05, 0.008)


def test_bad_objects_fail_clearly(compose_cfg):
    with pytest.raises(ValueError, match="known objects: .*glue_stick"):
        sim.resolve_object("glue")
    with pytest.raises(ValueError, match="no fields .*colour"):
        sim.resolve_object({"name": "vial", "colour": 1})
    with pytest.raises(ValueError, match="diameter must be positive"):
        sim.resolve_object({"name": "vial", "diameter": -1.0})
    with pytest.raises(Exception, match="diameter"):
        compose_cfg("task.object.diameter=wide")


@pytest.mark.parametrize("name", ["vial", "foam_roll"])
def test_tip_object_contacts_have_the_desk_stiffness_of_the_skin(name):
    """The mass-scaled pair solref gives the skin one force law against any object."""
    obj, tactile = sim.OBJECTS[name], TactipConfig()
    model = mujoco.MjModel.from_xml_string(
        scene.scene_xml(scene.SceneSpec(obj, tactile, RobotConfig(), 1 / 960))
    )
    tip_mass = model.body("left_ee").mass[0]
    k_skin = scene.stiffness(tip_mass, tactile.skin_solref, tactile.skin_solimp[1])
    expected = k_skin if not obj.soft else 1 / (1 / k_skin + 1 / obj.stiffness)
    pair = model.pair("left_skin_object")
    reduced = tip_mass * obj.mass / (tip_mass + obj.mass)
    assert scene.stiffness(reduced, pair.solref, pair.solimp[1]) == pytest.approx(expected)
    assert pair.friction[0] == pytest.approx(np.sqrt(tactile.friction * obj.friction))
    # skin, core and housing of both tips against the object and against the desk, the
    # object against the desk, and the knock-off rod against the object (its only contact)
    assert model.npair == 14
    rod = model.pair("knocker_object")
    assert {model.geom(int(rod.geom1[0])).name, model.geom(int(rod.geom2[0])).name} == {
        "knocker", "object"}
    assert model.geom("knocker").contype == 0 and model.geom("knocker").conaffinity == 0


@pytest.mark.parametrize("name", ["vial", "marker", "foam_roll"])
def test_desk_contacts_take_the_other_geoms_parameters_and_the_larger_friction(name):
    obj, tactile = sim.OBJECTS[name], TactipConfig()
    model = mujoco.MjModel.from_xml_string(
        scene.scene_xml(scene.SceneSpec(obj, tactile, RobotConfig(), 1 / 960, 0.95)))
    for other in ("object", "left_skin", "right_housing"):
        pair, geom = model.pair(f"table_{other}"), model.geom(other)
        assert np.allclose(pair.solref, geom.solref) and np.allclose(pair.solimp, geom.solimp)
        assert pair.friction[0] == pytest.approx(max(0.95, geom.friction[0]))
        assert pair.dim == max(3, geom.condim)
    data = mujoco.MjData(model)
    for _ in range(20):  # settle onto the desk
        mujoco.mj_step(model, data)
    desk_object = [c for c in data.contact[: data.ncon]
                   if {model.geom(c.geom[0]).name, model.geom(c.geom[1]).name}
                   == {"table", "object"}]
    assert len(desk_object) >= 1  # resting on the desk: explicit pairs only, no duplicates
    assert all(c.solref[0] == pytest.approx(model.geom("object").solref[0])
               for c in desk_object)


def test_soft_objects_rest_with_a_small_sag():
    env = sim.load("pinch_grasp", seed=0, object="foam_roll", render_tactile=False)
    home = env.reset().observation["proprio"]
    for _ in range(30):
        env.step(home)
    assert 0.0 < -env.physics.object_lift() < 5e-4
