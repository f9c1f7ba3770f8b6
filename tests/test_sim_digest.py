"""Whole episodes are bit for bit what they were before the environment was made thin.

``tests/sim_digests.json`` holds one record per machine, made by
``python -m tactile_lfd.testing.sim_digest``: per protocol a SHA-256 over every time step's
``qpos``, ``qvel``, mocap targets, applied forces, observations (tactile frames included),
reward, discount and step type, and the episode's end. The first was recorded at commit
edbf3ac (the task's Python hooks around every substep, ``np.isin`` in the taxel binding,
full-band rendering; the ``panda`` protocol, two Franka arms, at ca12046, before their
controller reused ``mj_step1``'s kinematics and bias force); each later one by a commit that
matched the records before it, on a machine where they do not apply (a record says which
and why). On a record's machine (CPU name, family and model, MuJoCo and NumPy) the digests
must match exactly; elsewhere vector kernels may round differently, so only the outcomes
are compared, and they must agree with every record.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tactile_lfd.testing import sim_digest

pytestmark = pytest.mark.e2e  # ten whole episodes, one of them at 640x480

RECORDS = json.loads((Path(__file__).parent / "sim_digests.json").read_text())["records"]


@pytest.fixture(scope="module")
def digests() -> dict[str, dict]:
    return sim_digest.digests()


def test_every_protocol_ends_as_before(digests):
    for record in RECORDS:
        assert set(digests) == set(record["protocols"])
        for name, recorded in record["protocols"].items():
            got = digests[name]
            assert (got["steps"], got["outcome"]) == (recorded["steps"], recorded["outcome"]), name
            assert got["time"] == pytest.approx(recorded["time"], abs=1e-9), name
            assert (got["divergence"] is None) == (recorded["divergence"] is None), name
    kinds = {digests[f"diverge_{v}"]["divergence"] for v in sim_digest.DIVERGING}
    assert len(kinds) == 2 and all("invalid" in kind for kind in kinds)  # BADQPOS, BADQACC


def test_every_protocol_is_bit_identical_on_the_recording_machine(digests):
    here = sim_digest.machine()
    records = [record for record in RECORDS if record["machine"] == here]
    if not records:
        pytest.skip(f"digests recorded on {[r['machine'] for r in RECORDS]}, not {here}")
    for name, recorded in records[0]["protocols"].items():
        assert digests[name]["digest"] == recorded["digest"], name
        assert digests[name]["qpos"] == recorded["qpos"], name
