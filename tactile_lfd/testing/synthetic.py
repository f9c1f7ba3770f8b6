"""Synthetic episodes for tests and benchmarks: plausible streams without the simulator.

Frames show ~330 bright pins on a dark disc, pushed outwards by a contact that grows and
fades; poses move smoothly, the commands lead them slightly, with sparse spikes for the
median filter to remove. Rates follow the task: 60 Hz frames, 960 Hz poses and commands.
:func:`write_state_episode` writes one whose frames are stored as taxel states
(``data.frames=state``): a contact pressing and sliding, rendered by the real sensor model.
"""

from __future__ import annotations

from pathlib import Path

import cv2
import h5py
import numpy as np

from tactile_lfd.data.episode import TACTILE, Episode, EpisodeMeta, Stream
from tactile_lfd.data.episode_io import EpisodeWriter
from tactile_lfd.data.frames import sensor_json, state_renderer
from tactile_lfd.tactile.mjcf import pin_layout
from tactile_lfd.tactile.schema import TactipConfig

FPS = 60.0
STREAM_RATE = 960.0


def pin_frame(displacement: float, shape: tuple[int, int], rng: np.random.Generator) -> np.ndarray:
    """One TacTip-like frame: pins on a disc, pushed radially from the centre.

    Args:
        displacement: Contact strength in ``[0, 1]``.
        shape: ``(H, W)`` of the frame.
        rng: Noise source.

    Returns:
        ``(H, W, 3)`` uint8 RGB.
    """
    h, w = shape
    frame = np.full((h, w, 3), 12, dtype=np.uint8)
    radius = 0.45 * min(h, w)
    cv2.circle(frame, (w // 2, h // 2), int(radius), (30, 30, 30), -1)
    angles = np.linspace(0, 2 * np.pi, 330, endpoint=False) * 13.0
    rings = np.sqrt(np.linspace(0.02, 0.9, 330))
    bump = 1 + 0.25 * displacement * np.exp(-((rings - 0.3) ** 2) / 0.05)
    xs = w / 2 + radius * rings * bump * np.cos(angles)
    ys = h / 2 + radius * rings * bump * np.sin(angles)
    pin = max(1, int(0.018 * min(h, w)))
    for x, y in zip(xs, ys, strict=True):
        cv2.circle(frame, (int(x), int(y)), pin, (235, 235, 235), -1)
    noise = rng.normal(0.0, 4.0, frame.shape[:2])[..., None]
    return np.clip(frame + noise, 0, 255).astype(np.uint8)


def pose_trajectory(t: np.ndarray) -> np.ndarray:
    """Smooth ``(N, 12)`` poses of both arms at times ``t`` (positions m, rotation vectors)."""
    s = np.sin(2 * np.pi * 0.5 * t)[:, None]
    left = np.concatenate(
        [[0.0, 0.05, 0.02] + 0.01 * s * [1, -1, 1], [0.0, 1.2, 0.0] + 0.3 * s * [1, 0, 1]], axis=1
    )
    right = np.concatenate(
        [[0.0, -0.05, 0.02] + 0.01 * s * [1, 1, 1], [0.0, -1.2, 0.0] + 0.3 * s * [0, 1, 1]], axis=1
    )
    return np.concatenate([left, right], axis=1)


def synthetic_episode(
    name: str = "demo_0000",
    seconds: float = 1.0,
    frame_shape: tuple[int, int] = (120, 160),
    seed: int = 0,
    kind: str = "demo",
) -> Episode:
    """A whole episode with the required streams plus ``action``.

    Args:
        name: Episode name.
        seconds: Duration.
        frame_shape: ``(H, W)`` of the tactile frames.
        seed: Noise seed.
        kind: ``demo`` or ``cae_trial``.

    Returns:
        The episode (frames at ``k / 60`` s, poses at ``(i + 1) / 960`` s).
    """
    rng = np.random.default_rng(seed)
    t_frames = np.arange(int(seconds * FPS)) / FPS
    t_stream = np.arange(1, int(seconds * STREAM_RATE) + 1) / STREAM_RATE
    proprio = pose_trajectory(t_stream)
    command = pose_trajectory(t_stream + 0.02)
    spikes = rng.random(len(t_stream)) < 0.01
    command[spikes, :3] += 0.05
    contact = np.sin(np.pi * t_frames / seconds) ** 2
    streams = {
        "proprio": Stream(t_stream, proprio),
        "command": Stream(t_stream, command),
        "action": Stream(t_frames, pose_trajectory(t_frames + 0.02)),
    }
    for side, scale in (("left", 1.0), ("right", 0.8)):
        frames = np.stack([pin_frame(scale * c, frame_shape, rng) for c in contact])
        streams[f"tactile_{side}"] = Stream(t_frames, frames)
    meta = EpisodeMeta(name=name, kind=kind, source="synthetic", seed=seed, object="vial")
    return Episode(meta, streams)


def taxel_states(cfg: TactipConfig, count: int, seed: int = 0) -> np.ndarray:
    """``(count, P + 2)`` taxel states: a contact that presses, slides and lets go.

    Depth (m) is a bump around a point that moves across the skin, growing and fading
    over the episode; shear (N) follows the motion (:func:`~tactile_lfd.data.frames.state_vector`).
    """
    layout = pin_layout(cfg)
    flat = layout.image_coords  # (P, 2)
    rng = np.random.default_rng(seed)
    start, end = rng.uniform(-0.5, 0.5, (2, 2))
    phase = np.linspace(0.0, 1.0, count)
    press = cfg.skin_thickness * np.sin(np.pi * phase) ** 2  # (count,)
    centre = start + phase[:, None] * (end - start)  # (count, 2)
    sq = ((flat[None] - centre[:, None]) ** 2).sum(axis=-1)  # (count, P)
    depth = np.clip(press[:, None] * (1.0 - sq / 0.15), 0.0, None)
    shear = 2.0 * np.sin(np.pi * phase)[:, None] * (end - start)
    return np.concatenate([depth, shear], axis=1)


def write_state_episode(
    path: str | Path,
    name: str = "demo_0000",
    seconds: float = 0.2,
    frame_shape: tuple[int, int] = (48, 64),
    seed: int = 0,
    compression: str = "lzf",
) -> Path:
    """Write a synthetic episode whose tactile frames are stored as taxel states.

    The poses and commands are :func:`synthetic_episode`'s; the frames are the real
    sensor model's renderings of :func:`taxel_states` (``tactile`` defaults at
    ``frame_shape``), both sensors with the same sensor config.

    Returns:
        The episode file.
    """
    episode = synthetic_episode(name, seconds, (8, 8), seed)
    cfg = TactipConfig(height=frame_shape[0], width=frame_shape[1])
    renderer = state_renderer(sensor_json(cfg))
    sensors = dict.fromkeys(TACTILE, cfg)
    with EpisodeWriter(path, episode.meta, compression, sensors=sensors) as writer:
        for stream, data in episode.streams.items():
            if stream not in TACTILE:
                writer.append(stream, data.time, data.value)
        for i, stream in enumerate(TACTILE):
            states = taxel_states(cfg, len(episode.streams[stream].time), seed + i)
            writer.append(stream, episode.streams[stream].time, renderer.render(states), states)
        return writer.commit()


def damage_frame(path: Path, stream: str, index: int, dataset: str = "frames") -> None:
    """Overwrite stored bytes of one chunk of a stream's ``dataset`` (integrity checks).

    ``frames`` holds one frame a chunk; ``state`` (frames stored as taxel states) 1,024.
    """
    with h5py.File(path) as f:
        chunk = f[f"streams/{stream}/{dataset}"].id.get_chunk_info(index)
    with open(path, "r+b") as f:
        f.seek(chunk.byte_offset + chunk.size // 2)
        f.write(bytes(min(64, chunk.size // 2)))
