"""Disk and speed of each way to store tactile frames, on real recorded episodes.

Records one demonstration and one CAE trial in simulation at the paper's 640x480 camera
(``--size``) with ``data.frames=state``, then writes the same episodes again in each
storage mode -- pixels (``data.frames=raw``) with lzf (today's default), gzip-4 or no
filter, and taxel states (``data.frames=state``) with lzf or gzip-4 -- streaming one control
step at a time as the recorder does, and reads them back in 64-frame slices and through the
paper's preprocessing (256 px), in interleaved rounds (medians). Lossless RGB H.264
(``libx264rgb -qp 0``, one MP4 per TacTip, :class:`tactile_lfd.media.H264Writer`) is measured
beside them for scale: what a real recording could use. A "frame" is one sensor's image.

The paper-scale figures extrapolate the measured bytes per frame (tactile datasets) and per
control step (every other stream) to 5 demonstrations + 20 CAE trials of 1,500 frames, two
sensors. Writes ``benchmarks/results/storage.json`` and prints a Markdown table.

    python benchmarks/bench_storage.py [--size 640 480] [--repeats 2] [--tiny]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import cv2
import h5py
import numpy as np
from common import parse, save

from tactile_lfd.config import compose
from tactile_lfd.data.episode import TACTILE
from tactile_lfd.data.episode_io import EpisodeFile, EpisodeWriter
from tactile_lfd.data.frames import STATE
from tactile_lfd.data.preprocess import preprocess_episode
from tactile_lfd.data.schema import PreprocessConfig
from tactile_lfd.demos.collect import collect
from tactile_lfd.media import H264Writer, read_video

MODES = {  # name: (data.frames, data.compression)
    "raw-lzf": ("raw", "lzf"),
    "raw-gzip": ("raw", "gzip"),
    "raw-none": ("raw", "none"),
    "state-lzf": ("state", "lzf"),
    "state-gzip": ("state", "gzip"),
}
BASELINE = "raw-lzf"
PAPER_EPISODES, PAPER_FRAMES = 25, 1500  # 5 demos + 20 CAE trials, ~1,500 frames each
PAPER = PreprocessConfig(image_size=256, image_median_kernel=5)
SLICE = 64  # frames read at once, as preprocess.chunk_frames
TINY = {"size": [64, 64], "repeats": 1, "short": True}


def record(size: tuple[int, int], root: Path, short: bool) -> list[Path]:
    """One demo and one CAE trial recorded with ``data.frames=state``; their files."""
    overrides = [
        f"tactile.width={size[0]}",
        f"tactile.height={size[1]}",
        "data.frames=state",
        "data.num_demos=1",
        "data.num_heldout_demos=0",
        "data.num_cae_trials=1",
        "collect.workers=1",
        "collect.progress=false",
    ]
    if short:
        overrides += ["task.hold_duration=0.2", "collect.cae_trial_time=0.5"]
    collect(compose(overrides), root)
    return sorted(root.glob("*/*.h5"))


def load(path: Path) -> dict[str, Any]:
    """Every stream of an episode in memory, the tactile ones with their taxel states."""
    with EpisodeFile(path) as f, h5py.File(path) as h5:
        streams = {n: (f.time(n), f.read(n)) for n in f.stream_names}
        states = {n: h5[f"streams/{n}/state"][()] for n in TACTILE}
        sensors = {n: json.loads(h5[f"streams/{n}"].attrs["sensor"]) for n in TACTILE}
        return {"meta": f.meta, "streams": streams, "states": states, "sensors": sensors}


def write(path: Path, episode: dict[str, Any], mode: str) -> None:
    """Write ``episode`` in ``mode``, the frames one control step at a time (the recorder's)."""
    frames, compression = MODES[mode]
    path.unlink(missing_ok=True)
    sensors = episode["sensors"] if frames == STATE else None
    streams = episode["streams"]
    with EpisodeWriter(path, episode["meta"], compression, sensors=sensors) as writer:
        for name, (t, value) in streams.items():
            if name not in TACTILE:
                writer.append(name, t, value)
        for k in range(len(streams[TACTILE[0]][0])):
            for name in TACTILE:
                state = episode["states"][name][k] if sensors else None
                writer.append(name, streams[name][0][k], streams[name][1][k], state=state)
        writer.commit()


def read_slices(path: Path) -> None:
    """Read both tactile streams in :data:`SLICE`-frame slices."""
    with EpisodeFile(path) as f:
        for name in TACTILE:
            for start in range(0, len(f.time(name)), SLICE):
                f.read(name, slice(start, start + SLICE))


def preprocess(path: Path) -> None:
    with EpisodeFile(path) as f:
        preprocess_episode(f, PAPER)


def tactile_bytes(path: Path) -> int:
    """Bytes the tactile streams' datasets take in the file."""
    with h5py.File(path) as f:
        return sum(
            f[f"streams/{n}/{key}"].id.get_storage_size()
            for n in TACTILE
            for key in f[f"streams/{n}"]
        )


def timed(fn: Callable[[], object]) -> float:
    start = time.perf_counter()
    fn()
    return time.perf_counter() - start


def h264(folder: Path, episode: dict[str, Any]) -> dict[str, float]:
    """Lossless RGB H.264 of each tactile stream: bytes, write and read seconds, exactness."""
    sizes, exact, write_s, read_s = 0, True, 0.0, 0.0
    for name in TACTILE:
        frames = episode["streams"][name][1]
        path = folder / f"{name}.mp4"
        path.unlink(missing_ok=True)

        def encode(p: Path = path, frames: np.ndarray = frames) -> None:
            with H264Writer(p, fps=60, lossless=True) as video:
                for frame in frames:
                    video.write(frame)

        write_s += timed(encode)
        decoded: list[np.ndarray] = []
        read_s += timed(lambda p=path, out=decoded: out.extend(read_video(p)))
        exact &= len(decoded) == len(frames) and all(
            np.array_equal(a, b) for a, b in zip(decoded, frames, strict=True)
        )
        sizes += path.stat().st_size
    return {"tactile_bytes": sizes, "write_s": write_s, "read_s": read_s, "exact": exact}


def run(size: tuple[int, int], repeats: int, short: bool) -> dict[str, Any]:
    """Every measurement, by mode: sizes, rates, paper-scale extrapolation."""
    os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    cv2.setNumThreads(1)
    modes = [*MODES, "h264-lossless"]
    out: dict[str, dict[str, Any]] = {
        m: {"tactile_bytes": 0, "file_bytes": 0, "write_s": [], "read_s": [], "preprocess_s": []}
        for m in modes
    }
    frames = steps = 0
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for source in record(size, tmp / "recorded", short):
            episode = load(source)
            steps += len(episode["streams"][TACTILE[0]][0])
            frames += sum(len(episode["streams"][n][0]) for n in TACTILE)
            for _ in range(repeats):  # interleaved rounds: every mode once per round
                for mode in MODES:
                    path = tmp / f"{mode}.h5"
                    out[mode]["write_s"].append(
                        timed(lambda p=path, m=mode, e=episode: write(p, e, m))
                    )
                    out[mode]["read_s"].append(timed(lambda p=path: read_slices(p)))
                    out[mode]["preprocess_s"].append(timed(lambda p=path: preprocess(p)))
                video = h264(tmp, episode)
                for key in ("write_s", "read_s"):
                    out["h264-lossless"][key].append(video[key])
            for mode in MODES:
                path = tmp / f"{mode}.h5"
                out[mode]["tactile_bytes"] += tactile_bytes(path)
                out[mode]["file_bytes"] += path.stat().st_size
            out["h264-lossless"]["tactile_bytes"] += video["tactile_bytes"]
            out["h264-lossless"]["exact"] = (
                out["h264-lossless"].get("exact", True) and video["exact"]
            )
            del episode
    # streams besides the tactile ones, per control step (the same bytes in every mode)
    other_per_step = (out[BASELINE]["file_bytes"] - out[BASELINE]["tactile_bytes"]) / steps
    results = {}
    for mode, m in out.items():
        per_frame = m["tactile_bytes"] / frames
        paper = PAPER_EPISODES * PAPER_FRAMES * (2 * per_frame + other_per_step)
        results[mode] = {
            "tactile_bytes_per_frame": per_frame,
            "paper_scale_gb": paper / 1e9,
            # the median over rounds of each episode's seconds, summed over episodes
            "write_fps": frames / _median_total(m["write_s"], repeats),
            "read_fps": frames / _median_total(m["read_s"], repeats),
            "preprocess_256_fps": (
                frames / _median_total(m["preprocess_s"], repeats) if m["preprocess_s"] else None
            ),
            **({"bit_exact": m["exact"]} if "exact" in m else {}),
        }
    base = results[BASELINE]
    for r in results.values():
        r["smaller_than_lzf"] = base["tactile_bytes_per_frame"] / r["tactile_bytes_per_frame"]
        r["paper_smaller_than_lzf"] = base["paper_scale_gb"] / r["paper_scale_gb"]
    return {
        "modes": results,
        "frames": frames,
        "steps": steps,
        "other_bytes_per_step": other_per_step,
        "raw_bytes_per_frame": size[0] * size[1] * 3,
    }


def _median_total(seconds: list[float], repeats: int) -> float:
    """Per episode (``repeats`` consecutive rounds each) the median, summed."""
    return sum(statistics.median(seconds[i : i + repeats]) for i in range(0, len(seconds), repeats))


LABELS = {
    "raw-lzf": "pixels, lzf (`data.frames=raw`, the default before)",
    "raw-gzip": "pixels, gzip-4 (`data.compression=gzip`)",
    "raw-none": "pixels, no filter (`data.compression=none`)",
    "state-lzf": "taxel states, lzf (`data.frames=state`)",
    "state-gzip": "taxel states, gzip-4",
    "h264-lossless": "for scale: lossless RGB H.264 MP4 per TacTip (not an episode format)",
}


def markdown(record: dict[str, Any]) -> str:
    """The results as a Markdown table."""
    r = record["results"]
    w, h = record["size"]
    lines = [
        f"One demonstration and one CAE trial recorded at {w}x{h} ({r['frames']} frames, "
        f"{r['steps']} control steps; other streams {r['other_bytes_per_step'] / 1e3:.1f} kB "
        f"a step in every mode); paper scale: {PAPER_EPISODES} episodes x {PAPER_FRAMES:,} "
        "frames x 2 sensors. Rates on one core, medians of "
        f"{record['repeats']} interleaved rounds; read: 64-frame slices; preprocess: the "
        "whole episode to 256 px (decode/render + features + sync).",
        "",
        "| Storage | tactile bytes/frame | smaller than lzf | paper scale (GB) | write "
        "(frames/s) | read (frames/s) | preprocess 256 px (frames/s) |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for mode, m in r["modes"].items():
        pre = "" if m["preprocess_256_fps"] is None else f"{m['preprocess_256_fps']:,.0f}"
        exact = "" if "bit_exact" not in m else f" (bit-exact: {m['bit_exact']})"
        lines.append(
            f"| {LABELS[mode]}{exact} | {m['tactile_bytes_per_frame']:,.0f} | "
            f"{m['smaller_than_lzf']:,.1f}x | {m['paper_scale_gb']:,.2f} | "
            f"{m['write_fps']:,.0f} | {m['read_fps']:,.0f} | {pre} |"
        )
    lines += ["", f"Uncompressed: {r['raw_bytes_per_frame']:,} bytes a frame."]
    return "\n".join(lines)


def main() -> None:
    """Run the benchmark and write its results."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, nargs=2, default=[640, 480], metavar=("W", "H"))
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--short", action="store_true", help="short episodes (tiny runs)")
    args = parse(parser, TINY)
    record = {
        "size": args.size,
        "repeats": args.repeats,
        "results": run(tuple(args.size), args.repeats, args.short),
        "machine": {"h5py": h5py.__version__, "hdf5": h5py.version.hdf5_version},
    }
    save("storage", record, markdown(record), args.tiny)


if __name__ == "__main__":
    main()
