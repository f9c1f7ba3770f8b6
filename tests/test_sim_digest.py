"""Whole episodes are bit for bit what they were before the environment was made thin.

``tests/sim_digests.json`` was recorded at commit edbf3ac (the task's Python hooks around
every substep, ``np.isin`` in the taxel binding, full-band rendering) by
``python -m tactile_lfd.testing.sim_digest``: per protocol a SHA-256 over every time step's
``qpos``, ``qvel``, mocap targets, applied forces, observations (tactile frames included),
reward, discount and step type (the ``panda`` protocol, two Franka arms, was recorded at
ca12046, before their controller reused ``mj_step1``'s kinematics and bias force, with
``sim_digest.roll_and_lift`` of that checkout). On the machine that recorded them (same CPU
model, MuJoCo and NumPy) the digests must match exactly; elsewhere BLAS kernels may round
differently, so only the outcomes are compared.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tactile_lfd.testing import sim_digest

pytestmark = pytest.mark.e2e  # ten whole episodes, one of them at 640x480

RECORDED = json.loads((Path(__file__).parent / "sim_digests.json").read_text())


@pytest.fixture(scope="module")
def digests() -> dict[str, dict]:
    return sim_digest.digests()


def test_every_protocol_ends_as_before(digests):
    assert set(digests) == set(RECORDED["protocols"])
    for name, recorded in RECORDED["protocols"].items():
        got = digests[name]
        assert (got["steps"], got["outcome"]) == (recorded["steps"], recorded["outcome"]), name
        assert got["time"] == pytest.approx(recorded["time"], abs=1e-9), name
        assert (got["divergence"] is None) == (recorded["divergence"] is None), name
    kinds = {digests[f"diverge_{v}"]["divergence"] for v in sim_digest.DIVERGING}
    assert len(kinds) == 2 and all("invalid" in kind for kind in kinds)  # BADQPOS, BADQACC


def test_every_protocol_is_bit_identical_on_the_recording_machine(digests):
    if sim_digest.machine() != RECORDED["machine"]:
        pytest.skip(f"digests recorded on {RECORDED['machine']}, not {sim_digest.machine()}")
    for name, recorded in RECORDED["protocols"].items():
        assert digests[name]["digest"] == recorded["digest"], name
        assert digests[name]["qpos"] == recorded["qpos"], name
