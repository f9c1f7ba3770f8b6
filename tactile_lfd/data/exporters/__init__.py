"""Episodes -> standard dataset formats (``stage=export``).

``lerobot`` (:mod:`.lerobot`: a LeRobot v3 dataset folder) and ``robomimic``
(:mod:`.robomimic`: one HDF5 file); both store the episodes on their frames' clock
(:mod:`.frames`).
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Sequence
from pathlib import Path
from typing import Any

from tactile_lfd.data.exporters.lerobot import write_lerobot
from tactile_lfd.data.exporters.robomimic import write_robomimic
from tactile_lfd.data.schema import ExportFormat


def export_episodes(
    files: Sequence[Path], cfg: Any, env_args: dict[str, Any], valid: Collection[str] = ()
) -> dict[str, Any]:
    """Write episode files in the format ``cfg.format`` to ``cfg.dst``.

    Args:
        files: The episode files, in the order the dataset indexes them.
        cfg: The ``export`` config node (``format``, ``dst``, ``lossless``, ``crf``).
        env_args: The task's description (robomimic's ``env_args``).
        valid: Names of the held-out demonstrations (robomimic's ``valid`` filter key).

    Returns:
        What the writer reports (``dst``, ``episodes``, ``frames``, ...) and the ``format``.
    """
    writers: dict[ExportFormat, Callable[[], dict[str, Any]]] = {
        ExportFormat.lerobot: lambda: write_lerobot(files, cfg.dst, cfg.lossless, cfg.crf),
        ExportFormat.robomimic: lambda: write_robomimic(files, cfg.dst, env_args, valid),
    }
    fmt = ExportFormat(cfg.format)
    return {"format": fmt.value, **writers[fmt]()}
