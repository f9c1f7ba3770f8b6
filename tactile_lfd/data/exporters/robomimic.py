"""Episodes -> one robomimic HDF5 file (``stage=export export.format=robomimic``).

robomimic's layout (``robomimic/utils/file_utils.py``, its dataset docs)::

    data/                      attrs: total (frames), env_args (JSON: env_name, type, env_kwargs)
      demo_<i>/                attrs: num_samples, tactile_lfd_name, kind, outcome
        actions  (T, 12)       the command issued at each frame
        rewards  (T,)          1 at the last frame of a successful episode, else 0
        dones    (T,)          1 at the last frame
        obs/proprio (T, 12), obs/tactile_left (T, H, W, 3) uint8, obs/tactile_right
        next_obs/...           the same, one frame later (the last frame repeated)
    mask/train, mask/valid     filter keys: the demos trained on and those held out
    mask/demo, mask/cae_trial  filter keys by kind

Frames, poses and commands as in the LeRobot export (:mod:`.frames`, float64 here); the
~1 kHz streams are not part of robomimic's layout and are left out.
"""

from __future__ import annotations

import json
from collections.abc import Collection, Sequence
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from tactile_lfd.data.atomic import staged
from tactile_lfd.data.episode import TACTILE
from tactile_lfd.data.episode_io import EpisodeFile
from tactile_lfd.data.exporters.frames import frame_table, frames


def write_robomimic(
    files: Sequence[Path], dst: str | Path, env_args: dict[str, Any],
    valid: Collection[str] = (),
) -> dict[str, Any]:
    """Write episode files as the robomimic dataset file ``dst``.

    Args:
        files: Episode files; file ``i`` becomes ``data/demo_<i>``.
        dst: The HDF5 file (must not exist; written beside it and moved there whole).
        env_args: robomimic's environment description (``env_name``, ``type``,
            ``env_kwargs``), stored as JSON in ``data.attrs["env_args"]``.
        valid: Names of the demonstrations held out of training (filter key ``valid``; the
            other demonstrations form ``train``).

    Returns:
        ``dst``, ``episodes`` and ``frames``.

    Raises:
        FileExistsError: If ``dst`` exists.
        ValueError: If ``files`` is empty.
        EpisodeError: If an episode cannot be read.
    """
    if not files:
        raise ValueError("no episode to export")
    masks: dict[str, list[str]] = {"train": [], "valid": []}
    total = 0
    with staged(Path(dst)) as tmp, h5py.File(tmp, "w") as out:
        data = out.create_group("data")
        for i, path in enumerate(files):
            demo = f"demo_{i}"
            with EpisodeFile(path) as episode:
                total += _write_demo(data.create_group(demo), episode)
                meta = episode.meta
            masks.setdefault(meta.kind, []).append(demo)
            if meta.kind == "demo":
                masks["valid" if meta.name in valid else "train"].append(demo)
        data.attrs["total"] = total
        data.attrs["env_args"] = json.dumps(env_args, default=str)
        for key, demos in masks.items():
            out.create_dataset(f"mask/{key}", data=np.array(demos, dtype="S"))
    return {"dst": str(dst), "episodes": len(files), "frames": total}


def _write_demo(group: h5py.Group, episode: EpisodeFile) -> int:
    """One episode as ``demo_<i>``; returns its frame count."""
    table = frame_table(episode)
    count = len(table.time)
    last = np.zeros(count)
    last[-1] = 1
    group.attrs.update({"num_samples": count, "tactile_lfd_name": episode.meta.name,
                        "kind": episode.meta.kind, "outcome": episode.meta.outcome})
    group["actions"] = table.action
    group["rewards"] = last * (episode.meta.outcome == "success")
    group["dones"] = last.astype(np.int64)
    later = np.minimum(np.arange(count) + 1, count - 1)
    for obs, rows in (("obs", slice(None)), ("next_obs", later)):
        group[f"{obs}/proprio"] = table.state[rows]
    for side in TACTILE:  # a chunk of frames at a time: next_obs[j] is frame j + 1
        offset = 0
        for chunk in frames(episode, table, side):
            if not offset:
                obs, following = (group.create_dataset(
                    f"{name}/{side}", shape=(count, *chunk.shape[1:]), dtype=np.uint8,
                    compression="gzip", chunks=(1, *chunk.shape[1:]))
                    for name in ("obs", "next_obs"))
            obs[offset:offset + len(chunk)] = chunk
            following[max(offset - 1, 0):offset + len(chunk) - 1] = chunk[0 if offset else 1:]
            offset += len(chunk)
        following[count - 1] = obs[count - 1]
    return count
