"""Digests of whole pinch-grasp episodes, to show that a change of the env changes nothing.

Each protocol plays the open-loop roll-and-lift (:mod:`tactile_lfd.sim.open_loop`) in an
environment of the real composed config and hashes, at every time step, the physics state
(``qpos``, ``qvel``, mocap targets), every observation array (tactile frames included), the
reward, the discount and the step type; the protocols cover the nominal task, the rig's
uncertainty, random pushes, the knock-off, both kinds of divergence and ``robot=panda``.

    python -m tactile_lfd.testing.sim_digest    # one record: {"machine", "protocols"}

``tests/test_sim_digest.py`` compares them with the records of ``tests/sim_digests.json``
(``records``: one per machine, with the commit it was recorded at and why). Digests are
bit-exact, so a record holds on its machine only (:func:`machine`: the CPU's name, family
and model, MuJoCo, NumPy; the same name covers CPU generations whose vector kernels round
differently); the outcomes hold everywhere.
"""

from __future__ import annotations

import hashlib
import json
import platform
from pathlib import Path
from typing import Any

import dm_env
import mujoco
import numpy as np

from tactile_lfd.config import compose
from tactile_lfd.sim import open_loop
from tactile_lfd.sim.registry import make_env

SMALL = ("tactile.width=64", "tactile.height=64")
NOMINAL = "task/uncertainty=none"  # recorded before the rig became the default task
PROTOCOLS: dict[str, tuple[tuple[str, ...], dict[str, Any]]] = {
    "nominal": (("seed=0", NOMINAL, "tactile.width=128", "tactile.height=128"), {}),
    "rig": (("seed=3", "task/uncertainty=rig", *SMALL), {}),
    "push": (("seed=1", "task=pinch_grasp_disturbance", NOMINAL, *SMALL), {}),
    "knock_off": (
        ("seed=0", "task=pinch_grasp_regrasp", NOMINAL, *SMALL), {"time_limit": 6.0}
    ),
    "rig_knock_off": (
        ("seed=5", "task=pinch_grasp_regrasp", "task/uncertainty=rig", *SMALL),
        {"time_limit": 5.0},
    ),
    "no_render": (("seed=2", NOMINAL), {"render_tactile": False}),
    "paper_camera": (
        ("seed=4", NOMINAL, "tactile.width=640", "tactile.height=480"), {"time_limit": 2.0}
    ),
    "panda": (("seed=0", NOMINAL, "robot=panda", *SMALL), {"time_limit": 4.0}),
}
"""Name: (config overrides, environment overrides) of each roll-and-lift protocol."""
DIVERGING = (np.nan, 1e6)
"""Values of the first action's x that end an episode as diverged (one protocol each)."""


def _feed(digest: Any, env: Any, time_step: dm_env.TimeStep) -> None:
    data = env.physics.data.ptr
    for array in (data.qpos, data.qvel, data.mocap_pos, data.mocap_quat, data.xfrc_applied):
        digest.update(np.ascontiguousarray(array).tobytes())
    for key, value in time_step.observation.items():
        digest.update(key.encode())
        digest.update(np.ascontiguousarray(value).tobytes())
    digest.update(repr((time_step.step_type.value, time_step.reward, time_step.discount)).encode())


def _summary(env: Any, digest: Any, steps: int) -> dict[str, Any]:
    return {
        "digest": digest.hexdigest(),
        "steps": steps,
        "outcome": env.task.outcome.value,
        "divergence": env.divergence,
        "time": float(env.physics.data.time),
        "qpos": [float(v) for v in env.physics.data.qpos],
    }


def roll_and_lift(overrides: tuple[str, ...], env_overrides: dict[str, Any]) -> dict[str, Any]:
    """The digest of one roll-and-lift episode and its end state."""
    env = make_env(compose(list(overrides)), **env_overrides)
    digest = hashlib.sha256()
    steps = 0

    def record(time_step: dm_env.TimeStep) -> None:
        nonlocal steps
        steps += 1
        _feed(digest, env, time_step)

    open_loop.run(env, on_step=record)
    return _summary(env, digest, steps)


def diverging(value: float) -> dict[str, Any]:
    """Ten steps at home, then an action with ``x = value``; then a step that resets."""
    env = make_env(compose(["seed=0", NOMINAL, *SMALL]))
    digest = hashlib.sha256()
    time_step = env.reset()
    home = time_step.observation["proprio"]
    for _ in range(10):
        _feed(digest, env, time_step)
        time_step = env.step(home)
    action = home.copy()
    action[0] = value
    time_step = env.step(action)
    _feed(digest, env, time_step)
    summary = _summary(env, digest, 12)
    _feed(digest, env, env.step(home))  # a new episode
    summary["digest"] = digest.hexdigest()
    return summary


def machine() -> dict[str, str | None]:
    """What bit-exact digests depend on besides the code: the CPU, MuJoCo, NumPy.

    The CPU is its name and, from ``/proc/cpuinfo``, its family and model: a virtual
    machine's name may be only the vendor's line ("AMD EPYC"), which spans generations
    (two hosts of that name gave other digests of the same episodes, with the same end
    states).
    """
    cpuinfo = Path("/proc/cpuinfo")
    lines = cpuinfo.read_text().splitlines() if cpuinfo.exists() else []
    fields: dict[str, str] = {}
    for line in lines:
        key, _, value = line.partition(":")
        fields.setdefault(key.strip(), value.strip())
    return {
        "cpu": fields.get("model name") or platform.processor() or platform.machine(),
        "cpu_family": fields.get("cpu family"),
        "cpu_model": fields.get("model"),
        "mujoco": mujoco.__version__,
        "numpy": np.__version__,
    }


def digests() -> dict[str, dict[str, Any]]:
    """Every protocol's summary, by name."""
    out = {name: roll_and_lift(*spec) for name, spec in PROTOCOLS.items()}
    out.update({f"diverge_{value}": diverging(value) for value in DIVERGING})
    return out


if __name__ == "__main__":
    print(json.dumps({"machine": machine(), "protocols": digests()}, indent=1))
