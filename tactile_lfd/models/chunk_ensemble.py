"""How a chunked policy turns its predicted chunks into one command per step.

A head predicting chunks of K frames (:mod:`tactile_lfd.models.bc_net`) gives, for the
current frame, one prediction per chunk that is still live (made fewer than K steps ago).
:class:`ChunkEnsemble` keeps those chunks for one episode and blends them:

- ``replan_every`` = 1 (the default): a chunk is predicted every step and the command is
  the mean of the last K chunks' predictions for now, weighted ``exp(decay * age)``
  (temporal ensembling, after ACT; age in steps, 0 for the newest).
- ``replan_every`` = R > 1 (beyond the paper): a chunk is predicted every R-th step only,
  and between those the live chunks' predictions are executed as they are, open loop (the
  ``action horizon`` of Diffusion Policy; with R = K one chunk at a time, ACT without its
  ensemble). The live chunks' predictions are blended with the same weights.
"""

from __future__ import annotations

import functools
import math
from collections import deque

import numpy as np


class ChunkEnsemble:
    """One episode's live chunks, and the command they give at each step.

    Args:
        chunk: K, the frames per chunk.
        decay: The weight exponent per step of age.
        replan_every: R, steps between predicted chunks, in ``[1, chunk]``.

    Raises:
        ValueError: If ``replan_every`` is outside ``[1, chunk]``.

    Attributes:
        chunks: The live ``(K, 12)`` chunks, newest first.
        steps: Steps taken so far in the episode.
    """

    def __init__(self, chunk: int, decay: float, replan_every: int = 1) -> None:
        if not 1 <= replan_every <= chunk:
            raise ValueError(f"policy.replan_every={replan_every}: must lie in [1, "
                             f"policy.chunk={chunk}]")
        self.chunk, self.decay, self.replan_every = int(chunk), float(decay), int(replan_every)
        self.chunks: deque[np.ndarray] = deque(maxlen=math.ceil(chunk / replan_every))
        self.steps = 0

    @property
    def due(self) -> bool:
        """Whether this step predicts a new chunk (every ``replan_every``-th, from the first)."""
        return self.steps % self.replan_every == 0

    @property
    def newest_age(self) -> int:
        """Steps since the newest chunk was predicted (0 on a step that predicts one)."""
        return self.steps % self.replan_every

    def command(self, chunk: np.ndarray | None) -> np.ndarray:
        """Add this step's ``(K, 12)`` chunk (``None`` unless :attr:`due`); the ``(12,)`` command.

        Raises:
            ValueError: If a chunk is given on a step that is not due, or none on one that is.
        """
        if (chunk is not None) != self.due:
            raise ValueError(f"step {self.steps}: a chunk is due every {self.replan_every} "
                             f"steps, got {'one' if chunk is not None else 'none'}")
        if chunk is not None:
            self.chunks.appendleft(chunk)
        ages, weights, total = ensemble_weights(self.newest_age, len(self.chunks),
                                                self.replan_every, self.chunk, self.decay)
        predictions = np.array([c[age] for age, c in zip(ages, self.chunks, strict=False)])
        self.steps += 1
        return (weights @ predictions / total).astype(np.float32)


@functools.lru_cache(maxsize=1024)
def ensemble_weights(newest_age: int, count: int, spacing: int, chunk: int, decay: float
                     ) -> tuple[tuple[int, ...], np.ndarray, float]:
    """The ages of ``count`` chunks still live, newest first, their weights and the sum.

    The newest was predicted ``newest_age`` steps ago, each older one ``spacing`` steps
    before it; a chunk of ``chunk`` frames is live while its age is below ``chunk``. Weights
    ``exp(decay * (age - oldest age))`` (read-only: they are cached, one step of every
    episode asks for them).
    """
    ages = newest_age + spacing * np.arange(count)
    ages = ages[ages < chunk]
    weights = np.exp(decay * (ages - ages[-1]))
    weights.flags.writeable = False
    return tuple(ages.tolist()), weights, weights.sum()
