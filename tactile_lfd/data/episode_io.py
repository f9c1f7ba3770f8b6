"""Reading and writing episode files (the HDF5 layout of :mod:`tactile_lfd.data.episode`).

Writers stream samples into a temporary file and move it into place only when the episode
is whole (:class:`EpisodeWriter`), so long episodes never sit in memory and an interrupted
recording leaves no partial file. Readers (:class:`EpisodeFile`) check the layout when they
open a file and raise :class:`~tactile_lfd.data.episode.EpisodeError` naming the file and
the problem; frames are read lazily, in slices.

A simulated tactile stream may be stored as the taxel states that render its frames
(:mod:`tactile_lfd.data.frames`) instead of its pixels; readers render them again, checked
against each frame's recorded CRC-32, so every reader sees the same frames either way.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from types import TracebackType
from typing import Any

import h5py
import numpy as np

from tactile_lfd.data.atomic import AbortOnExit, commit, temp_path
from tactile_lfd.data.episode import (
    REQUIRED_STREAMS,
    Episode,
    EpisodeError,
    EpisodeMeta,
    Stream,
    check_stream,
    is_image_stream,
)
from tactile_lfd.data.finite import NonFiniteError, first_non_finite, require_finite
from tactile_lfd.data.frames import RAW, STATE, frame_digests, sensor_json, state_renderer

# HDF5 filters by name; on camera frames lzf writes ~3x faster than gzip, which is only
# ~1.2-1.7x smaller (benchmarks/bench_data.py)
COMPRESSION: dict[str, dict[str, Any]] = {
    "gzip": {"compression": "gzip", "compression_opts": 4},
    "lzf": {"compression": "lzf"},
    "none": {},
}
DEFAULT_COMPRESSION = "lzf"
VECTOR_CHUNK_ROWS = 1024
STATE_CHUNK_ROWS = 64  # taxel states (2.7 kB a row) decoded for a 64-frame read
BLOCK_BYTES = 32 * 2**20  # buffered samples (all streams) written to the file at once


def value_key(name: str) -> str:
    """The dataset holding stream ``name``'s samples: ``frames`` for images, else ``value``."""
    return "frames" if is_image_stream(name) else "value"


STATE_KEYS = ("state", "digest")
"""The datasets of a tactile stream stored as states: ``(F, P + 2)`` float64 taxel states
(:func:`~tactile_lfd.data.frames.state_vector`) and ``(F,)`` uint32 CRC-32 of each frame."""


class EpisodeWriter(AbortOnExit):
    """Appends timestamped samples to an episode file, committed atomically.

    Example::

        with EpisodeWriter(path, meta) as w:
            w.append("proprio", t, poses)        # (n,), (n, 12); call again to extend
            ...
            w.commit()                           # without it, nothing is written

    Args:
        path: The episode file to create (``<dataset>/<name>.h5``).
        meta: The episode's metadata; :attr:`meta` may be updated until :meth:`commit`.
        compression: A key of :data:`COMPRESSION`, for every dataset.
        block_bytes: Buffered bytes written to the file at once.
        sensors: Tactile streams to store as taxel states, by name, each with the config of
            the simulated sensor that renders them (``TactipConfig``, dict or node): their
            :meth:`append` takes the states too, checked to render the frames given.
    """

    def __init__(
        self,
        path: str | Path,
        meta: EpisodeMeta,
        compression: str = DEFAULT_COMPRESSION,
        block_bytes: int = BLOCK_BYTES,
        sensors: Mapping[str, Any] | None = None,
    ) -> None:
        if compression not in COMPRESSION:
            raise ValueError(f"compression {compression!r} not in {sorted(COMPRESSION)}")
        sensors = dict(sensors or {})
        wrong = [name for name in sensors if not is_image_stream(name)]
        if wrong:
            raise ValueError(
                f"streams {wrong} hold no frames: only tactile streams can be stored as "
                "taxel states"
            )
        self._sensors = {name: sensor_json(cfg) for name, cfg in sensors.items()}
        self.path = Path(path)
        self.meta = meta
        self._filters = {**COMPRESSION[compression], "fletcher32": True}
        self._tmp = temp_path(self.path)
        self._file: h5py.File | None = h5py.File(self._tmp, "w")
        self._streams = self._file.create_group("streams")
        self._last_time: dict[str, float] = {}
        self._counts: dict[str, int] = {}  # samples appended per stream
        self._shapes: dict[str, tuple[int, ...]] = {}
        self._pending: dict[str, list[dict[str, np.ndarray]]] = {}
        self._pending_bytes = 0
        self._block_bytes = block_bytes

    def append(self, name: str, time: Any, value: Any, state: Any = None) -> None:
        """Append samples to stream ``name`` (created on first use).

        Samples are checked at once and buffered; they reach the file in blocks of about
        ``block_bytes`` (many small appends to compressed chunks are slow), at the latest
        on :meth:`commit`.

        Args:
            name: Stream name (see the layout in :mod:`tactile_lfd.data.episode`).
            time: ``(n,)`` seconds (or a scalar for one sample), later than the last ones.
            value: ``(n, ...)`` samples (or one sample without the leading axis).
            state: For a stream stored as states (``sensors``): its ``(n, P + 2)`` taxel
                states (:func:`~tactile_lfd.data.frames.state_vector`); else ``None``.

        Raises:
            ValueError: If the samples break the format or hold a NaN or infinity
                (:class:`~tactile_lfd.data.finite.NonFiniteError`), naming the stream; or,
                for a stream stored as states, if ``state`` is missing or does not render
                the frames given (naming the sample).
        """
        time = np.array(time, dtype=np.float64)
        value = np.array(value)
        if time.ndim == 0:
            time, value = time[None], value[None]
            state = None if state is None else np.asarray(state)[None]
        if (state is not None) != (name in self._sensors):
            raise ValueError(
                f"stream {name!r}: taxel states are given with the frames of, and only of, "
                "a stream stored as states (EpisodeWriter's sensors)"
            )
        if not is_image_stream(name):
            value = value.astype(np.float64)
        check_stream(name, time, value.shape, value.dtype)
        require_finite(value, f"stream {name!r}", offset=self._counts.get(name, 0))
        self._counts[name] = self._counts.get(name, 0) + len(value)
        if name in self._last_time and time[0] <= self._last_time[name]:
            raise ValueError(
                f"stream {name!r}: time {time[0]:.6f} s is not after the last sample "
                f"({self._last_time[name]:.6f} s)"
            )
        shape = self._shapes.setdefault(name, value.shape[1:])
        if shape != value.shape[1:]:
            raise ValueError(
                f"stream {name!r}: sample shape {value.shape[1:]} differs from the first "
                f"samples' {shape}"
            )
        self._last_time[name] = float(time[-1])
        if state is None:
            block = {"time": time, value_key(name): value}
        else:
            block = {"time": time, **self._states(name, value, state)}
        self._pending.setdefault(name, []).append(block)
        self._pending_bytes += sum(array.nbytes for array in block.values())
        if self._pending_bytes >= self._block_bytes:
            self.flush()

    def _states(self, name: str, frames: np.ndarray, state: Any) -> dict[str, np.ndarray]:
        """The datasets of :data:`STATE_KEYS` for frames of a stream stored as states."""
        renderer = state_renderer(self._sensors[name])
        state = np.asarray(state, dtype=np.float64)
        first = self._counts[name] - len(frames)  # the samples' index in the stream
        if state.shape != (len(frames), renderer.num_pins + 2):
            raise ValueError(
                f"stream {name!r}: taxel states of shape {state.shape} for {len(frames)} "
                f"frames, expected ({len(frames)}, {renderer.num_pins + 2})"
            )
        require_finite(state, f"stream {name!r}: taxel state", offset=first)
        rendered = renderer.render(state)
        same = (rendered == frames).reshape(len(frames), -1).all(axis=1)
        if not same.all():
            raise ValueError(
                f"stream {name!r}: sample {first + int(np.argmin(same))}: the taxel state "
                "does not render the frame given (the frame is not the sensor's plain "
                "rendering; record its pixels: data.frames=raw)"
            )
        return {"state": state, "digest": frame_digests(frames)}

    def flush(self) -> None:
        """Write the buffered samples of every stream to the (temporary) file."""
        for name, blocks in self._pending.items():
            arrays = {key: np.concatenate([b[key] for b in blocks]) for key in blocks[0]}
            if name not in self._streams:
                self._create(name, arrays)
            group = self._streams[name]
            for key, array in arrays.items():
                ds = group[key]
                n = ds.shape[0]
                ds.resize(n + len(array), axis=0)
                ds[n:] = array
        self._pending.clear()
        self._pending_bytes = 0

    def commit(self) -> Path:
        """Write the metadata, close the file and move it into place.

        Returns:
            The episode file's path.

        Raises:
            ValueError: If a required stream is missing (nothing is written).
        """
        assert self._file is not None, "EpisodeWriter already closed"
        self.flush()
        missing = [n for n in REQUIRED_STREAMS if n not in self._streams]
        if missing:
            self.abort()
            raise ValueError(f"episode {self.meta.name!r}: missing streams {missing}")
        self._file.attrs.update(self.meta.to_attrs())
        self._file.close()
        self._file = None
        commit(self._tmp, self.path)
        return self.path

    def abort(self) -> None:
        """Discard everything written so far."""
        self._pending.clear()
        if self._file is not None:
            self._file.close()
            self._file = None
        self._tmp.unlink(missing_ok=True)

    def _create(self, name: str, arrays: dict[str, np.ndarray]) -> None:
        """Stream ``name``'s group and datasets, shaped like the first samples ``arrays``."""
        group = self._streams.create_group(name)
        if name in self._sensors:
            group.attrs.update(
                {"storage": STATE, "sensor": self._sensors[name], "frame_shape": self._shapes[name]}
            )
        for key, array in arrays.items():
            frames = key == "frames"  # one compressed chunk per frame, no byte shuffle
            rows = {"frames": 1, "state": STATE_CHUNK_ROWS}.get(key, VECTOR_CHUNK_ROWS)
            tail = array.shape[1:]
            group.create_dataset(
                key, shape=(0, *tail), maxshape=(None, *tail), dtype=array.dtype,
                chunks=(rows, *tail), shuffle=not frames, **self._filters,
            )  # fmt: skip


def write_episode(
    path: str | Path, episode: Episode, compression: str = DEFAULT_COMPRESSION
) -> Path:
    """Write an in-memory episode to ``path`` atomically (its frames as pixels).

    Raises:
        ValueError: If the episode breaks the format (nothing is written).
    """
    episode.check()
    with EpisodeWriter(path, episode.meta, compression) as writer:
        for name, stream in episode.streams.items():
            writer.append(name, stream.time, stream.value)
        return writer.commit()


class EpisodeFile:
    """An episode file opened for reading; its layout is checked on opening.

    Timestamps are read at once (small); values stay on disk until :meth:`read`.

    Args:
        path: The episode file.

    Raises:
        EpisodeError: If the file cannot be opened, is not an episode, lacks a required
            stream, or a stream is malformed (lengths, timestamps, shapes).
    """

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        try:
            self._file = h5py.File(self.path, "r")
        except (OSError, ValueError) as err:
            raise EpisodeError(
                self.path, f"cannot be opened as HDF5 (truncated or corrupt file?): {err}"
            ) from None
        try:
            self.meta = EpisodeMeta.from_attrs(self._file.attrs)
            self._times = self._check_streams()
        except (ValueError, KeyError, OSError) as err:
            self._file.close()
            raise EpisodeError(self.path, str(err).strip("'\"")) from None

    @property
    def stream_names(self) -> list[str]:
        """Names of the streams in the file."""
        return list(self._times)

    def time(self, name: str) -> np.ndarray:
        """``(N,)`` timestamps of stream ``name`` (seconds)."""
        return self._times[name]

    def storage(self, name: str) -> str:
        """How stream ``name``'s samples are stored: ``state`` (re-rendered) or ``raw``."""
        return STATE if name in self._sensors else RAW

    def read(self, name: str, index: slice | np.ndarray = slice(None)) -> np.ndarray:
        """Read stream ``name``'s values (all, a slice or sorted indices).

        Frames stored as taxel states are rendered again and checked against their
        recorded CRC-32 (:mod:`tactile_lfd.data.frames`).

        Raises:
            EpisodeError: If the stored data cannot be decoded (checksum or filter error),
                holds a NaN or infinity (naming the stream and the first bad sample), or a
                re-rendered frame differs from the recorded one (naming the frame).
        """
        group = self._file["streams"][name]
        keys = STATE_KEYS if name in self._sensors else (value_key(name),)
        try:
            values, *digests = (group[key][index] for key in keys)
        except OSError as err:
            raise EpisodeError(self.path, f"stream {name!r}: unreadable data ({err})") from None
        samples = np.arange(len(self._times[name]))[index]  # the values' indices in the stream
        bad = first_non_finite(values)
        if bad is not None:
            error = NonFiniteError(
                f"stream {name!r}", (int(samples[bad[0]]), *bad[1:]), float(values[bad])
            )
            raise EpisodeError(self.path, str(error))
        if name not in self._sensors:
            return values
        frames = state_renderer(self._sensors[name]).render(values)
        wrong = np.flatnonzero(frame_digests(frames) != digests[0])
        if wrong.size:
            raise EpisodeError(
                self.path,
                f"stream {name!r}: frame {int(samples[wrong[0]])} rendered from its stored "
                f"taxel state differs from the recorded one ({wrong.size} of {len(frames)} "
                "frames read; CRC-32): the sensor's renderer or config changed since the "
                "recording; collect the episode again",
            )
        return frames

    def load(self) -> Episode:
        """The whole episode in memory."""
        streams = {n: Stream(self.time(n), self.read(n)) for n in self.stream_names}
        return Episode(self.meta, streams)

    def close(self) -> None:
        """Close the file."""
        self._file.close()

    def __enter__(self) -> EpisodeFile:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()

    def _check_streams(self) -> dict[str, np.ndarray]:
        if "streams" not in self._file:
            raise ValueError("no /streams group")
        group = self._file["streams"]
        missing = [n for n in REQUIRED_STREAMS if n not in group]
        if missing:
            raise ValueError(f"missing streams {missing} (has {sorted(group)})")
        times = {}
        self._sensors: dict[str, str] = {}
        for name in group:
            stream = group[name]
            stored = stream.attrs.get("storage", RAW)
            keys = STATE_KEYS if stored == STATE else (value_key(name),)
            if stored not in (RAW, STATE) or (stored == STATE and not is_image_stream(name)):
                raise ValueError(f"stream {name!r}: unknown storage {stored!r} (not raw or state)")
            for key in ("time", *keys):
                if key not in stream:
                    raise ValueError(f"stream {name!r}: no {key!r} dataset")
            times[name] = stream["time"][()]
            if stored == STATE:
                shape, dtype = self._check_states(name, stream, len(times[name]))
            else:
                shape, dtype = stream[keys[0]].shape, stream[keys[0]].dtype
            check_stream(name, times[name], shape, dtype)
        return times

    def _check_states(
        self, name: str, stream: h5py.Group, count: int
    ) -> tuple[tuple[int, ...], np.dtype]:
        """Check a stream stored as states; the shape and dtype of the frames it renders."""
        sensor = stream.attrs.get("sensor")
        if sensor is None:
            raise ValueError(
                f"stream {name!r}: stored as taxel states without the 'sensor' attribute "
                "(the config that renders them)"
            )
        try:
            renderer = state_renderer(str(sensor))
        except ValueError as err:
            raise ValueError(f"stream {name!r} (stored as taxel states): {err}") from None
        expected = {"state": (count, renderer.num_pins + 2), "digest": (count,)}
        for key, shape in expected.items():
            if stream[key].shape != shape:
                raise ValueError(
                    f"stream {name!r}: {key!r} has shape {stream[key].shape}, "
                    f"expected {shape} ({count} timestamps)"
                )
        self._sensors[name] = str(sensor)
        return (count, *renderer.frame_shape), np.dtype(np.uint8)


def read_episode(path: str | Path) -> Episode:
    """Read a whole episode file into memory.

    Raises:
        EpisodeError: Naming the file and the problem.
    """
    with EpisodeFile(path) as f:
        return f.load()
