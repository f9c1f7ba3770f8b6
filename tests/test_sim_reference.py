"""The physics the study depends on did not change with the simulator version.

The reference values were recorded with MuJoCo 4.0.1 and the scene before it moved from the
desk's ``solmix`` to explicit desk ``<pair>`` elements (commit fbc0034), by
``python -m tactile_lfd.sim.reference``; the same command on MuJoCo 4.1.0 and the new scene
gave the same numbers to 1e-10 m. The tolerances (a hundredth of a millimetre of taxel
depth, 2 % of frame change, a tenth of a millimetre of lift) are far below what a change of
the contact model makes (the press response moves by tenths of a millimetre per millimetre
of press) and above the last digits that a solver's floating-point order changes.
"""

from __future__ import annotations

import pytest

from tactile_lfd.sim import reference

PRESS_DEPTH_MM = {1: 0.0, 2: 1.07478, 3: 2.17175, 4: 3.30810}
PRESS_FRAME_CHANGE = {1: 0.0, 2: 1.22123, 3: 3.43490, 4: 6.96851}
PHASE_LIFTS_MM = [-0.01366, -0.01366, 0.16826, 5.44954, 73.38867, 73.85914]
FINAL_XY_MM = [1.95254, 8.60749]


@pytest.fixture(scope="module")
def cfg(compose_cfg):
    return compose_cfg(*reference.OVERRIDES)


def test_a_press_on_the_desk_reads_as_before(cfg):
    for row in reference.press_response(cfg):
        mm = round(row["press"] * 1e3)
        assert row["depth"] * 1e3 == pytest.approx(PRESS_DEPTH_MM[mm], abs=0.01), mm
        assert row["frame_change"] == pytest.approx(PRESS_FRAME_CHANGE[mm], rel=0.02, abs=0.01)


@pytest.mark.e2e  # a whole open-loop episode, as in test_sim_grasp.py
def test_the_reference_roll_and_lift_moves_the_vial_as_before(cfg):
    trace = reference.roll_and_lift_trace(cfg)
    assert trace["outcome"] == "success"
    assert trace["duration"] == pytest.approx(4.9, abs=1 / 60 + 1e-6)
    lifts = [lift * 1e3 for lift in trace["phase_lifts"]]
    assert lifts == pytest.approx(PHASE_LIFTS_MM, abs=0.1)
    assert [v * 1e3 for v in trace["final_xy"]] == pytest.approx(FINAL_XY_MM, abs=0.1)
