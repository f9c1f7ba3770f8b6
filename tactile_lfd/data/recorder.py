"""Recording environment timesteps into an episode file, stream by stream.

The recorder takes what the task's environment returns each control step (60 Hz) -- a
dict with ``proprio`` (12,), ``tactile_left``/``tactile_right`` (H, W, 3) uint8 and the
physics substeps' ``proprio_stream``/``command_stream`` (S, 12) -- plus the action that
produced it, and appends them to an :class:`~tactile_lfd.data.episode_io.EpisodeWriter`,
so frames go to disk as they come. Any other array observation (``object_pose``,
``taxel_depth_left``, ...) is kept as a 60 Hz stream of the same name.

Timing: observation ``k`` is at ``t_k`` (by default ``k * control_dt``); its ``S``
substep samples are at ``t_{k-1} + (i + 1) (t_k - t_{k-1}) / S``, ``i = 0..S-1``, so the
last one coincides with the frame. The first observation (after reset) has no substeps:
its ``proprio`` is the first measured pose, and no command exists yet. The action issued
after observation ``k`` is stored in the ``action`` stream at ``t_k``.

Simulated tactile streams may be stored as the taxel states that render them
(``sensors``, :mod:`tactile_lfd.data.frames`): each step then gives the states too.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from tactile_lfd.data.atomic import AbortOnExit
from tactile_lfd.data.dataset import Dataset
from tactile_lfd.data.episode import COMMAND, PROPRIO, EpisodeMeta
from tactile_lfd.data.episode_io import DEFAULT_COMPRESSION, EpisodeWriter

SUBSTEP_STREAMS = {"proprio_stream": PROPRIO, "command_stream": COMMAND}


class EpisodeRecorder(AbortOnExit):
    """Accumulates one episode's timesteps and commits it into a dataset.

    Example::

        with EpisodeRecorder(dataset, EpisodeMeta("demo_0000", seed=3)) as rec:
            ts = env.reset()
            rec.add(ts.observation)
            while not ts.last():
                action = expert(ts)
                ts = env.step(action)
                rec.add(ts.observation, action)
            rec.finish(outcome="success")

    Args:
        dataset: Where the episode goes (file ``<name>.h5``, registered in the manifest).
        meta: The episode's metadata (``outcome`` may be set at :meth:`finish`).
        control_dt: Seconds between observations, used when :meth:`add` gets no time.
        compression: HDF5 filter of the episode's datasets.
        sensors: Tactile streams to store as taxel states, each with its sensor's config
            (``None``: every frame as pixels); see
            :class:`~tactile_lfd.data.episode_io.EpisodeWriter`.
    """

    def __init__(
        self,
        dataset: Dataset,
        meta: EpisodeMeta,
        control_dt: float = 1.0 / 60.0,
        compression: str = DEFAULT_COMPRESSION,
        sensors: Mapping[str, Any] | None = None,
    ) -> None:
        self.dataset = dataset
        self.control_dt = control_dt
        self.sensors = dict(sensors or {})
        self._writer = EpisodeWriter(
            dataset.path(meta.name), meta, compression, sensors=self.sensors
        )
        self._time: float | None = None
        self._steps = 0

    def add(
        self,
        observation: Mapping[str, Any],
        action: np.ndarray | None = None,
        time: float | None = None,
        states: Mapping[str, np.ndarray] | None = None,
    ) -> None:
        """Append one control step.

        Args:
            observation: The environment's observation dict (see the module docstring).
            action: ``(12,)`` the action that led to this observation; ``None`` for the
                first observation only.
            time: The observation's time in seconds (default: ``control_dt`` times the
                number of observations added before).
            states: ``(P + 2,)`` taxel state of each stream of ``sensors``
                (:func:`~tactile_lfd.data.frames.state_vector`), when the frames were
                rendered.

        Raises:
            ValueError: If ``action`` is given for the first observation or missing for a
                later one, a state of ``sensors`` is missing or does not render its frame,
                or a key or sample breaks the format (naming it).
        """
        t = self._steps * self.control_dt if time is None else float(time)
        first = self._time is None
        if first != (action is None):
            raise ValueError(
                "the first observation takes no action, every later one needs the action "
                f"that produced it (step {self._steps}, action given: {action is not None})"
            )
        missing = [k for k in SUBSTEP_STREAMS if k not in observation]
        if missing and not first:
            raise ValueError(f"step {self._steps}: observation has no {missing}")
        states = states or {}
        missing = [k for k in self.sensors if k not in states or k not in observation]
        if missing:
            raise ValueError(
                f"step {self._steps}: streams {missing} are stored as taxel states: the step "
                "needs both their frames and their states"
            )
        if first:
            self._writer.append(PROPRIO, t, observation[PROPRIO])
        else:
            self._writer.append("action", self._time, action)
            for key, stream in SUBSTEP_STREAMS.items():
                samples = np.asarray(observation[key])
                fractions = np.arange(1, len(samples) + 1) / len(samples)
                self._writer.append(stream, self._time + (t - self._time) * fractions, samples)
        for key, value in observation.items():
            if key not in SUBSTEP_STREAMS and key != PROPRIO:
                self._writer.append(key, t, value, state=states.get(key))
        self._time = t
        self._steps += 1

    def finish(self, outcome: str | None = None, **extra: Any) -> Path:
        """Commit the episode into the dataset.

        Args:
            outcome: ``success``/``failure``/``unknown``, overriding the metadata's.
            **extra: Facts added to the metadata's ``extra`` dict.

        Returns:
            The episode file.
        """
        meta = self._writer.meta
        self._writer.meta = replace(
            meta,
            outcome=meta.outcome if outcome is None else outcome,
            extra={"num_steps": self._steps, **meta.extra, **extra},
        )
        path = self._writer.commit()
        self.dataset.register(path)
        return path

    def abort(self) -> None:
        """Discard the episode if it was not finished."""
        self._writer.abort()
