"""Real recordings written from an episode, for the importers' tests: ROS bags, videos + CSV.

:func:`write_bag` writes a real ROS 1 ``.bag`` or ROS 2 bag folder with the default topics of
:class:`~tactile_lfd.data.schema.ImporterConfig`; :func:`write_video_csv` two tactile videos
and ``poses.csv`` (and ``frames.csv``), the layout of
:mod:`tactile_lfd.data.importers.video_csv`.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path
from typing import Any

import cv2
import numpy as np
from rosbags.rosbag1 import Writer as Writer1
from rosbags.rosbag2 import Writer as Writer2
from rosbags.typesys import Stores, get_typestore
from scipy.spatial.transform import Rotation

from tactile_lfd.data.episode import Episode
from tactile_lfd.data.schema import ImporterConfig

ORIGIN_NS = 1_700_000_000_000_000_000
"""The bags' clock at the episode's time 0 (ns)."""
TOPICS = ImporterConfig().topics
ARMS = {"pose": "proprio", "command": "command"}
"""Topic and column prefix of each pose stream."""


def quat(rotvec: np.ndarray) -> np.ndarray:
    """Rotation vectors ``(..., 3)`` as quaternions ``(..., 4)`` ``x, y, z, w``."""
    return Rotation.from_rotvec(rotvec).as_quat()


def _bag_messages(
    episode: Episode, store: Any, ros1: bool, image_format: str, skip: Iterable[str]
) -> list[tuple[int, str, Any]]:
    """(time_ns, topic, message) of an episode, in time order."""
    types = store.types
    Time, Header = types["builtin_interfaces/msg/Time"], types["std_msgs/msg/Header"]  # noqa: N806

    def header(t_ns: int) -> Any:
        stamp = Time(sec=t_ns // 1_000_000_000, nanosec=t_ns % 1_000_000_000)
        return Header(seq=0, stamp=stamp, frame_id="") if ros1 else Header(stamp=stamp, frame_id="")

    msgs = []
    for side in ("left", "right"):
        stream = episode.streams[f"tactile_{side}"]
        for t, frame in zip(stream.time, stream.value, strict=True):
            t_ns = ORIGIN_NS + round(t * 1e9)
            if image_format in ("png", "jpeg"):
                ok, data = cv2.imencode(f".{image_format}", cv2.cvtColor(frame, cv2.COLOR_RGB2BGR))
                msg = types["sensor_msgs/msg/CompressedImage"](
                    header=header(t_ns), format=image_format, data=data.ravel()
                )
            else:
                pixels = cv2.cvtColor(frame, cv2.COLOR_RGB2BGR) if image_format == "bgr8" else frame
                h, w = frame.shape[:2]
                msg = types["sensor_msgs/msg/Image"](
                    header=header(t_ns), height=h, width=w, encoding=image_format,
                    is_bigendian=0, step=w * 3, data=pixels.ravel(),
                )  # fmt: skip
            msgs.append((t_ns, getattr(TOPICS, f"tactile_{side}"), msg))
        for prefix, stream_name in ARMS.items():
            stream = episode.streams[stream_name]
            for t, pose in zip(stream.time, stream.value, strict=True):
                t_ns = ORIGIN_NS + round(t * 1e9)
                arm = pose[:6] if side == "left" else pose[6:]
                q = quat(arm[3:])
                msg = types["geometry_msgs/msg/PoseStamped"](
                    header=header(t_ns),
                    pose=types["geometry_msgs/msg/Pose"](
                        position=types["geometry_msgs/msg/Point"](x=arm[0], y=arm[1], z=arm[2]),
                        orientation=types["geometry_msgs/msg/Quaternion"](
                            x=q[0], y=q[1], z=q[2], w=q[3]
                        ),
                    ),
                )
                msgs.append((t_ns, getattr(TOPICS, f"{prefix}_{side}"), msg))
    skipped = set(skip)
    return sorted((m for m in msgs if m[1] not in skipped), key=lambda m: m[0])


def write_bag(
    path: Path, episode: Episode, ros1: bool, image_format: str, skip: Iterable[str] = ()
) -> Path:
    """Write ``episode`` as a real ROS 1 ``.bag`` or ROS 2 bag folder.

    Args:
        path: The ``.bag`` file (ROS 1) or bag folder (ROS 2) to create.
        episode: Its tactile streams become images, its poses ``PoseStamped`` messages.
        ros1: ROS 1 (Noetic types) or ROS 2 (Humble types, storage version 9).
        image_format: ``rgb8``/``bgr8`` (raw ``Image``) or ``png``/``jpeg`` (compressed).
        skip: Topics left out.

    Returns:
        ``path``.
    """
    store = get_typestore(Stores.ROS1_NOETIC if ros1 else Stores.ROS2_HUMBLE)
    serialize = store.serialize_ros1 if ros1 else store.serialize_cdr
    writer = Writer1(path) if ros1 else Writer2(path, version=9)
    connections = {}
    with writer:
        for t_ns, topic, msg in _bag_messages(episode, store, ros1, image_format, skip):
            if topic not in connections:
                connections[topic] = writer.add_connection(topic, msg.__msgtype__, typestore=store)
            writer.write(connections[topic], t_ns, serialize(msg, msg.__msgtype__))
    return path


def write_video_csv(
    folder: Path, episode: Episode, fourcc: str, suffix: str, frames_csv: bool
) -> Path:
    """Write ``episode`` as two tactile videos and ``poses.csv`` (+ ``frames.csv``).

    Args:
        folder: The recording folder to create.
        episode: An episode whose ``proprio`` and ``command`` share their timestamps.
        fourcc: The videos' codec (``FFV1`` is lossless).
        suffix: The videos' suffix (``.avi``, ``.mp4``).
        frames_csv: Also write the frames' times.

    Returns:
        ``folder``.
    """
    folder.mkdir(parents=True)
    for side in ("left", "right"):
        frames = episode.streams[f"tactile_{side}"].value
        h, w = frames.shape[1:3]
        writer = cv2.VideoWriter(
            str(folder / f"tactile_{side}{suffix}"), cv2.VideoWriter_fourcc(*fourcc), 60, (w, h)
        )
        if not writer.isOpened():
            raise RuntimeError(f"OpenCV cannot write {fourcc} {suffix} videos")
        for frame in frames:
            writer.write(cv2.cvtColor(frame, cv2.COLOR_RGB2BGR))
        writer.release()
    t = episode.streams["proprio"].time
    columns, names = [t], ["time"]
    for prefix, stream in ARMS.items():
        value = episode.streams[stream].value
        if not np.array_equal(episode.streams[stream].time, t):
            raise ValueError("one CSV holds proprio and command: give them the same timestamps")
        for side, arm in (("left", value[:, :6]), ("right", value[:, 6:])):
            columns += [arm[:, :3], quat(arm[:, 3:])]
            names += [f"{prefix}_{side}_{f}" for f in ("x", "y", "z", "qx", "qy", "qz", "qw")]
    np.savetxt(folder / "poses.csv", np.column_stack(columns), delimiter=",",
               header=",".join(names), comments="", fmt="%.17g")
    if frames_csv:
        times = np.column_stack(
            [episode.streams["tactile_left"].time, episode.streams["tactile_right"].time]
        )
        np.savetxt(folder / "frames.csv", times, delimiter=",", header="time_left,time_right",
                   comments="", fmt="%.17g")
    return folder


def same_rate(episode: Episode) -> Episode:
    """``episode`` with its commands on the poses' timestamps (one CSV holds both)."""
    streams = dict(episode.streams)
    p, c = streams["proprio"], streams["command"]
    streams["command"] = type(c)(p.time, np.concatenate([c.value[:1], c.value])[: len(p.time)])
    return Episode(episode.meta, streams)
