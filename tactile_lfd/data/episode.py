"""The episode: one demonstration's native multi-rate streams, with timestamps and metadata.

An episode is stored as one HDF5 file (``<name>.h5``, see :mod:`tactile_lfd.data.episode_io`)
in a dataset folder with a ``manifest.json`` (see :mod:`tactile_lfd.data.dataset`)::

    /                        attrs: format="tactile_lfd.episode", format_version=1,
                                    name, kind, source, outcome, [seed], [object],
                                    [demonstrator], config (JSON), extra (JSON)
    /streams/proprio/time    (N,) float64 s       measured poses, ~1 kHz
    /streams/proprio/value   (N, 12) float64      [p_l(3), r_l(3), p_r(3), r_r(3)], m / rad
    /streams/command/time    (M,) float64 s       commanded poses, ~1 kHz
    /streams/command/value   (M, 12) float64      same layout as proprio
    /streams/tactile_left/time    (F,) float64 s  camera frames, 60 Hz
    /streams/tactile_left/frames  (F, H, W, 3) uint8 RGB, one chunk per frame, compressed
    /streams/tactile_right/{time,frames}
                             or, simulated and ``data.frames=state``, instead of frames:
    /streams/tactile_left/state   (F, P+2) float64 taxel depth (P,) m, shear (2,) N
    /streams/tactile_left/digest  (F,) uint32      CRC-32 of each recorded frame
                                    attrs: storage="state", sensor (JSON), frame_shape
                                    (rendered again when read: tactile_lfd.data.frames)
    /streams/<other>/{time,value}   optional: action (the policy's 60 Hz output),
                                    object_pose (7,), taxel_depth_left/right (330,), ...

Rotations are rotation vectors (axis-angle, radians) in the world frame, as in the
environment's ``proprio`` observation. Times are seconds from the episode's start and
strictly increasing within a stream. Every dataset carries a Fletcher-32 checksum, so a
flipped bit is an error on reading, never silently wrong data.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

FORMAT = "tactile_lfd.episode"
FORMAT_VERSION = 1
KINDS = ("demo", "cae_trial")
OUTCOMES = ("success", "failure", "unknown")

PROPRIO = "proprio"
COMMAND = "command"
TACTILE = ("tactile_left", "tactile_right")
REQUIRED_STREAMS = (PROPRIO, COMMAND, *TACTILE)
# trailing shape of each known vector stream's values; images are (H, W, 3) uint8
VECTOR_SHAPES: dict[str, tuple[int, ...]] = {
    PROPRIO: (12,),
    COMMAND: (12,),
    "action": (12,),
    "object_pose": (7,),
    "taxel_depth_left": (330,),
    "taxel_depth_right": (330,),
}


class EpisodeError(ValueError):
    """An episode file that cannot be used, with the file and the problem.

    Attributes:
        path: The episode file.
        problem: What is wrong with it, in words.
    """

    def __init__(self, path: str | Path, problem: str) -> None:
        self.path = Path(path)
        self.problem = problem
        super().__init__(f"{self.path}: {problem}")


def is_image_stream(name: str) -> bool:
    """Whether stream ``name`` holds camera frames (stored as ``frames``, not ``value``)."""
    return name in TACTILE


def check_stream(name: str, time: np.ndarray, value_shape: tuple[int, ...], dtype: Any) -> None:
    """Check one stream's timestamps and values against the format.

    Args:
        name: Stream name.
        time: ``(N,)`` timestamps in seconds.
        value_shape: Shape of the values, ``(N, ...)``.
        dtype: dtype of the values.

    Raises:
        ValueError: Naming the stream and the problem (callers add the file).
    """
    if time.ndim != 1:
        raise ValueError(f"stream {name!r}: time has shape {time.shape}, expected (N,)")
    if len(time) != value_shape[0]:
        raise ValueError(f"stream {name!r}: {len(time)} timestamps but {value_shape[0]} values")
    if not len(time):
        raise ValueError(f"stream {name!r}: no samples")
    if not np.all(np.isfinite(time)):
        raise ValueError(f"stream {name!r}: timestamps are not all finite")
    steps = np.diff(time)
    if np.any(steps <= 0):
        i = int(np.argmax(steps <= 0))
        raise ValueError(
            f"stream {name!r}: timestamps not strictly increasing at index {i + 1} "
            f"({time[i]:.6f} s then {time[i + 1]:.6f} s)"
        )
    tail = tuple(value_shape[1:])
    if is_image_stream(name):
        if len(tail) != 3 or tail[2] != 3 or np.dtype(dtype) != np.uint8:
            raise ValueError(
                f"stream {name!r}: frames have shape {tuple(value_shape)} {np.dtype(dtype)}, "
                "expected (N, H, W, 3) uint8"
            )
    elif name in VECTOR_SHAPES and tail != VECTOR_SHAPES[name]:
        raise ValueError(
            f"stream {name!r}: values have shape {tuple(value_shape)}, "
            f"expected (N, {', '.join(map(str, VECTOR_SHAPES[name]))})"
        )


@dataclass(frozen=True)
class Stream:
    """Timestamped samples of one signal.

    Attributes:
        time: ``(N,)`` float64 seconds, strictly increasing.
        value: ``(N, ...)``: ``(N, 12)`` poses, ``(N, H, W, 3)`` uint8 frames, ...
    """

    time: np.ndarray
    value: np.ndarray


@dataclass
class EpisodeMeta:
    """What an episode is and how it went; stored as the file's root attributes.

    Attributes:
        name: Unique within its dataset; also the file's stem.
        kind: ``demo`` (a grasp demonstration) or ``cae_trial`` (random contact).
        source: ``sim``, ``rosbag``, ``video_csv``, ...
        outcome: ``success``, ``failure`` or ``unknown``.
        seed: The simulation seed, if any.
        object: Name of the grasped object, if known.
        demonstrator: Who or what demonstrated (a scripted expert's name, an operator).
        config: The config the episode was produced with (JSON-serialisable).
        extra: Source-specific facts, e.g. the recording's time origin (JSON-serialisable).
    """

    name: str
    kind: str = "demo"
    source: str = "sim"
    outcome: str = "unknown"
    seed: int | None = None
    object: str | None = None
    demonstrator: str | None = None
    config: dict[str, Any] = field(default_factory=dict)
    extra: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"episode {self.name!r}: kind {self.kind!r} not in {KINDS}")
        if self.outcome not in OUTCOMES:
            raise ValueError(f"episode {self.name!r}: outcome {self.outcome!r} not in {OUTCOMES}")

    def to_attrs(self) -> dict[str, Any]:
        """The HDF5 root attributes (``None`` fields left out, dicts as JSON)."""
        attrs: dict[str, Any] = {"format": FORMAT, "format_version": FORMAT_VERSION}
        for key in ("name", "kind", "source", "outcome", "seed", "object", "demonstrator"):
            if getattr(self, key) is not None:
                attrs[key] = getattr(self, key)
        attrs["config"] = json.dumps(self.config, sort_keys=True, default=str)
        attrs["extra"] = json.dumps(self.extra, sort_keys=True, default=str)
        return attrs

    @classmethod
    def from_attrs(cls, attrs: Any) -> EpisodeMeta:
        """Inverse of :meth:`to_attrs`.

        Raises:
            ValueError: If the attributes are not an episode's.
        """
        if attrs.get("format") != FORMAT:
            raise ValueError(f"attribute format is {attrs.get('format')!r}, expected {FORMAT!r}")
        if int(attrs.get("format_version", -1)) > FORMAT_VERSION:
            raise ValueError(
                f"format_version {attrs['format_version']} is newer than this code's "
                f"{FORMAT_VERSION}"
            )
        seed = attrs.get("seed")
        return cls(
            name=str(attrs["name"]),
            kind=str(attrs.get("kind", "demo")),
            source=str(attrs.get("source", "unknown")),
            outcome=str(attrs.get("outcome", "unknown")),
            seed=None if seed is None else int(seed),
            object=_optional_str(attrs.get("object")),
            demonstrator=_optional_str(attrs.get("demonstrator")),
            config=json.loads(attrs.get("config", "{}")),
            extra=json.loads(attrs.get("extra", "{}")),
        )


@dataclass
class Episode:
    """An episode held in memory (small episodes, tests, importers' output).

    Attributes:
        meta: Metadata.
        streams: By name; must hold at least :data:`REQUIRED_STREAMS`.
    """

    meta: EpisodeMeta
    streams: dict[str, Stream]

    def check(self) -> None:
        """Check that the required streams exist and every stream is well formed.

        Raises:
            ValueError: Naming the episode, the stream and the problem.
        """
        missing = [n for n in REQUIRED_STREAMS if n not in self.streams]
        if missing:
            raise ValueError(f"episode {self.meta.name!r}: missing streams {missing}")
        for name, s in self.streams.items():
            try:
                check_stream(name, np.asarray(s.time), np.shape(s.value), np.asarray(s.value).dtype)
            except ValueError as err:
                raise ValueError(f"episode {self.meta.name!r}: {err}") from None


def _optional_str(value: Any) -> str | None:
    return None if value is None else str(value)
