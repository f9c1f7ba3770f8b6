"""ROS 1 and ROS 2 bags -> episodes, through ``rosbags`` (pure Python, no ROS install).

A bag (a ROS 1 ``.bag`` file or a ROS 2 bag folder with ``metadata.yaml``) holds one
episode on six topics (names in ``importer.topics``):

* ``tactile_left``, ``tactile_right``: ``sensor_msgs/Image`` (``rgb8``, ``bgr8``,
  ``rgba8``, ``bgra8`` or ``mono8``) or ``sensor_msgs/CompressedImage`` (JPEG, PNG);
* ``pose_left``, ``pose_right``: ``geometry_msgs/PoseStamped``, the measured poses;
* ``command_left``, ``command_right``: ``geometry_msgs/PoseStamped``, the commands.

Messages are timed by their header stamp (``importer.use_header_stamp``; the bag's receive
time if false or if the stamp is zero), as seconds from the bag's start. Quaternions become
rotation vectors; the right arm's poses are interpolated onto the left arm's timestamps to
form the ``(N, 12)`` ``proprio`` and ``command`` streams. Frames stream to disk in bag
order; a frame not later than its predecessor is dropped (and counted in the log).
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

import cv2
import numpy as np
from rosbags.highlevel import AnyReader, AnyReaderError
from rosbags.typesys import Stores, get_typestore

from tactile_lfd.data.dataset import Dataset
from tactile_lfd.data.episode import COMMAND, PROPRIO, TACTILE, EpisodeError, EpisodeMeta
from tactile_lfd.data.episode_io import EpisodeWriter
from tactile_lfd.data.finite import require_finite
from tactile_lfd.data.importers.common import episode_name, join_arms, pose_from_quat, sorted_unique

log = logging.getLogger(__name__)

POSE_TYPE = "geometry_msgs/msg/PoseStamped"
IMAGE_TYPES = ("sensor_msgs/msg/Image", "sensor_msgs/msg/CompressedImage")
# the pose streams and the (left, right) topic keys of importer.topics that form them
POSE_STREAMS = {PROPRIO: ("pose_left", "pose_right"), COMMAND: ("command_left", "command_right")}
TOPIC_KEYS = (*TACTILE, *POSE_STREAMS[PROPRIO], *POSE_STREAMS[COMMAND])
# raw encodings: channels and the OpenCV conversion to RGB
RAW_ENCODINGS: dict[str, tuple[int, int | None]] = {
    "rgb8": (3, None),
    "bgr8": (3, cv2.COLOR_BGR2RGB),
    "rgba8": (4, cv2.COLOR_RGBA2RGB),
    "bgra8": (4, cv2.COLOR_BGRA2RGB),
    "mono8": (1, cv2.COLOR_GRAY2RGB),
}


def find_recordings(src: Path) -> list[Path]:
    """The bags at ``src``: itself if it is one, else the bags directly inside it."""
    if _is_bag(src):
        return [src]
    return sorted(p for p in src.iterdir() if _is_bag(p)) if src.is_dir() else []


def import_recording(bag: Path, dataset: Dataset, cfg: Any) -> Path:
    """Import one bag as an episode of ``dataset`` (registered in its manifest).

    Args:
        bag: The bag file or folder.
        dataset: Destination.
        cfg: The ``importer`` config node.

    Returns:
        The episode file.

    Raises:
        EpisodeError: Naming the bag and the problem (unreadable bag, missing topic,
            unexpected message type or encoding, a NaN or infinite pose, arms that do not
            overlap in time).
    """
    name = episode_name(bag.stem if bag.is_file() else bag.name)
    typestore = get_typestore(Stores(cfg.typestore))
    try:
        with AnyReader([bag], default_typestore=typestore) as reader:
            return _import(bag, name, reader, dataset, cfg)
    except EpisodeError:
        raise
    except (AnyReaderError, OSError, ValueError, KeyError) as err:
        raise EpisodeError(bag, str(err)) from None


def _import(bag: Path, name: str, reader: AnyReader, dataset: Dataset, cfg: Any) -> Path:
    topics = {key: getattr(cfg.topics, key) for key in TOPIC_KEYS}
    _check_topics(bag, reader, topics)
    by_topic = {topic: key for key, topic in topics.items()}
    origin = reader.start_time
    meta = EpisodeMeta(
        name=name,
        kind=str(cfg.kind),
        source="rosbag",
        extra={"source_path": str(bag), "time_origin_ns": int(origin)},
    )
    poses: dict[str, tuple[list[float], list[np.ndarray]]] = {
        key: ([], []) for key in topics if key not in TACTILE
    }
    last_frame = {key: -np.inf for key in TACTILE}
    dropped = dict.fromkeys(TACTILE, 0)
    connections = [c for c in reader.connections if c.topic in by_topic]
    with EpisodeWriter(dataset.path(name), meta, str(cfg.compression)) as writer:
        for connection, bag_time, raw in reader.messages(connections=connections):
            key = by_topic[connection.topic]
            msg = reader.deserialize(raw, connection.msgtype)
            t = (_stamp_ns(msg, bag_time, cfg.use_header_stamp) - origin) * 1e-9
            if key in TACTILE:
                if t <= last_frame[key]:
                    dropped[key] += 1
                    continue
                writer.append(key, t, _decode_image(connection.topic, connection.msgtype, msg))
                last_frame[key] = t
            else:
                poses[key][0].append(t)
                position, q = msg.pose.position, msg.pose.orientation
                poses[key][1].append(
                    np.array([position.x, position.y, position.z, q.x, q.y, q.z, q.w])
                )
        for key, count in dropped.items():
            if count:
                log.warning("%s: %s: dropped %d out-of-order frames", bag, topics[key], count)
        for stream, arms in POSE_STREAMS.items():
            left, right = (_pose_samples(topics[k], *poses[k]) for k in arms)
            writer.append(stream, *join_arms(stream, left, right))
        path = writer.commit()
    dataset.register(path)
    return path


def _pose_samples(
    topic: str, times: list[float], poses: list[np.ndarray]
) -> tuple[np.ndarray, np.ndarray]:
    """One topic's ``(M,)`` sorted times and ``(M, 6)`` poses from its ``(7,)`` messages.

    Raises:
        NonFiniteError: If a message holds a NaN or infinity (naming the topic and message).
    """
    stacked = np.stack(poses)
    require_finite(stacked, f"topic {topic} (message, [x, y, z, qx, qy, qz, qw])")
    return sorted_unique(topic, np.array(times), pose_from_quat(stacked))


def _check_topics(bag: Path, reader: AnyReader, topics: dict[str, str]) -> None:
    present = {topic: info.msgtype for topic, info in reader.topics.items()}
    missing = [f"{t} (importer.topics.{k})" for k, t in topics.items() if t not in present]
    if missing:
        raise EpisodeError(bag, f"missing topics {missing}; the bag has {sorted(present.items())}")
    for key, topic in topics.items():
        expected = IMAGE_TYPES if key in TACTILE else (POSE_TYPE,)
        if present[topic] not in expected:
            raise EpisodeError(bag, f"topic {topic} is {present[topic]}, expected {expected}")
    empty = [t for t in topics.values() if not reader.topics[t].msgcount]
    if empty:
        raise EpisodeError(bag, f"topics without messages: {empty}")


def _stamp_ns(msg: Any, bag_time: int, use_header_stamp: bool) -> int:
    stamp = msg.header.stamp
    header_ns = int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)
    return header_ns if use_header_stamp and header_ns else bag_time


def _decode_image(topic: str, msgtype: str, msg: Any) -> np.ndarray:
    """``(H, W, 3)`` uint8 RGB of an ``Image`` or ``CompressedImage`` message."""
    if msgtype == IMAGE_TYPES[1]:
        bgr = cv2.imdecode(np.asarray(msg.data, dtype=np.uint8), cv2.IMREAD_COLOR)
        if bgr is None:
            raise ValueError(f"{topic}: cannot decode a {msg.format!r} compressed image")
        return cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)
    if msg.encoding not in RAW_ENCODINGS:
        raise ValueError(f"{topic}: image encoding {msg.encoding!r} not in {sorted(RAW_ENCODINGS)}")
    channels, conversion = RAW_ENCODINGS[msg.encoding]
    rows = np.asarray(msg.data, dtype=np.uint8).reshape(msg.height, msg.step)
    image = rows[:, : msg.width * channels].reshape(msg.height, msg.width, channels)
    return image if conversion is None else cv2.cvtColor(image, conversion)


def _is_bag(path: Path) -> bool:
    return (path.is_file() and path.suffix == ".bag") or (path / "metadata.yaml").is_file()
