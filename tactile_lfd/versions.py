"""The package versions this project supports, checked when a job starts.

pip enforces ``requires-python`` and the bounds in ``pyproject.toml`` at install; an
environment changed afterwards (``pip install -U mujoco``, a torch built elsewhere) is caught
here, before any simulator or network is built, with the supported range and the install
command that restores the tested set (``constraints.txt``).
"""

from __future__ import annotations

import importlib.metadata as metadata
import os
import platform
from collections.abc import Callable

from packaging.requirements import Requirement
from packaging.specifiers import SpecifierSet
from packaging.version import Version

DISTRIBUTION = "tactile_lfd"
CHECKED = ("mujoco", "dm-control", "torch")
"""Packages whose version changes physics, loading or numerics: checked at start."""
RESTORE = 'pip install -c constraints.txt torch==2.13.0 -e ".[dev]"'
SIMULATION_REVISION = 3
"""The revision of the simulated task's physics and scripted expert. Bumped by every change
that alters what a simulated episode records (2: the re-grasp trials' knock-off rod, the
object's rolling friction on the desk; 3: the rig's uncertainties drawn by default, the
expert finding the desk by touch and counting a contact from 0.45 mm, not 0.3, its
arm-aware technique on ``robot=panda``, and the elastomer summing only the touching pins'
rows), it is part of the keys of collected
datasets and cached evaluations, so that none recorded before is reused."""
KNOCK_OFF_REVISION = 2
"""The revision of the re-grasp trials' knock-off rod (:mod:`tactile_lfd.sim.knock_off`; 2: a
rod tilted with its held object stops before its lower end reaches the object resting on
the desk). Part of the keys of what a knock-off can change: every closed-loop roll-out's
(evaluations, DAgger, saliency; the ``regrasp`` protocol turns the knock-off on) and a
dataset's collected with it on (``task.knock_off.enabled``). Datasets without it, the
default tasks', keep their keys: their episodes are bit for bit as before."""
KNOCK_OFF_TASKS = ("pinch_grasp_regrasp",)
"""The tasks that knock the object off whatever ``task.knock_off.enabled`` says
(:func:`tactile_lfd.sim.registry.pinch_grasp_regrasp`)."""
UNSET_ROBOT_KEYS = ("arm",)
"""``robot`` keys added with a ``None`` default after caches existed (``arm``: ``robot=panda``);
cache keys leave them out while unset, so a ``robot=floating`` config keeps its keys."""
ADDED_POLICY_KEYS = {"ssim_feature": "ssim", "lr_schedule": "constant", "replan_every": 1}
"""``policy`` keys added after BC networks were cached and policies saved, with the value
every earlier one had: at it, a key stays out of the BC network's cache key (cached
networks keep theirs), and a policy file saved before the key existed reads it as that."""
ADDED_DEMONSTRATOR_KEYS = {
    "params": {"arm_pitch": 0.0, "arm_pitch_clearance": 0.0, "touch_steepest": None,
               "arm_slim_roll_time": None, "arm_slim_radius": 0.007,
               "arm_big_lift_time": None, "arm_big_radius": 0.0085, "arm_lift_ease": 0.0,
               "arm_big_roll_ease": 0.0}
}
"""``demonstrator`` keys added after demonstrations were collected, with the value every
earlier collection had: at it, a key stays out of the datasets' and evaluations' keys (a
``robot=panda`` run with level tips reuses what was recorded before pitched tips existed)."""
ARM_ONLY_DEMONSTRATOR_KEYS = ("arm_pitch", "arm_pitch_clearance", "arm_slim_roll_time",
                              "arm_slim_radius", "arm_big_lift_time", "arm_big_radius",
                              "arm_lift_ease", "arm_big_roll_ease")
"""``demonstrator.params`` keys read on an arm only: out of every key while ``robot.arm`` is
unset (the floating rig's keys do not change with them)."""
ORACLE_REVISION = 3
"""The revision of the anchored expert's labelling (``ScriptedDemonstrator.anchor``), part of
the ``dagger`` stage's key (1: the planned phases by the expert's own clock; 2: from the
other agent's tips towards the plan's end at the plan's speed; 3: also the grasp frame's yaw
and the tips' roll taken from the other agent)."""
SKIP = "TACTILE_LFD_SKIP_VERSION_CHECK"
"""Set (to anything) to skip :func:`check`: ``tools/deps.py upstream`` tries newer releases."""


class UnsupportedVersionError(RuntimeError):
    """An installed Python or package is outside the range this project supports."""


def _installed(name: str) -> Version | None:
    try:
        return Version(metadata.version(name))
    except metadata.PackageNotFoundError:
        return None


def out_of_range(
    requirements: list[str],
    requires_python: str,
    python: Version,
    installed: Callable[[str], Version | None],
    packages: tuple[str, ...] = CHECKED,
) -> list[str]:
    """What lies outside the supported ranges (empty: nothing).

    Args:
        requirements: Requirement lines (``"mujoco>=4.0.1,<4.1.1"``); those with a marker
            (extras) and those not in ``packages`` are skipped.
        requires_python: The supported Pythons (``">=3.11,<3.12"``).
        python: The running Python's version.
        installed: The installed version of a distribution, ``None`` if missing.
        packages: The distributions to check.

    Returns:
        One line per problem, naming the package, its version and the supported range.
    """
    found = []
    if python not in SpecifierSet(requires_python):
        found.append(f"Python {python} (supported: {requires_python})")
    for line in requirements:
        requirement = Requirement(line)
        if requirement.marker is not None or requirement.name not in packages:
            continue
        version = installed(requirement.name)
        if version is None:
            found.append(f"{requirement.name} is not installed (supported: {requirement})")
        elif not requirement.specifier.contains(version, prereleases=True):
            found.append(f"{requirement.name} {version} (supported: {requirement})")
    return found


def problems() -> list[str]:
    """:func:`out_of_range` for this environment and the installed ``tactile_lfd``'s ranges.

    A source tree that is not installed has no metadata, and nothing is checked.
    """
    try:
        meta = metadata.metadata(DISTRIBUTION)
    except metadata.PackageNotFoundError:
        return []
    return out_of_range(
        metadata.requires(DISTRIBUTION) or [],
        meta.get("Requires-Python") or "",
        Version(platform.python_version()),
        _installed,
    )


def check() -> None:
    """Raise :class:`UnsupportedVersionError` naming every version out of range.

    Nothing is checked while the environment variable ``TACTILE_LFD_SKIP_VERSION_CHECK`` is
    set.

    Raises:
        UnsupportedVersionError: With the supported ranges and the command that installs
            the tested set.
    """
    found = [] if os.environ.get(SKIP) else problems()
    if found:
        raise UnsupportedVersionError(
            "tactile_lfd does not support this environment: " + "; ".join(found)
            + f". Install the tested versions with: {RESTORE}"
        )
