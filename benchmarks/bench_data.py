"""Benchmark of the data pipeline on one CPU core.

Measures the paper's tactile preprocessing at 256x256 (image pipeline + SSIM against the
first frame, from 640x480 raw frames), each half on its own, scikit-image's SSIM for
scale, whole-episode preprocessing from an episode file (HDF5 decode included), and
episode file write/read rates for each compression. Frames are synthetic 640x480 TacTip-like
images with the sensor's camera noise (``tactile_lfd.testing.synthetic``). A "frame" is one
sensor's image. Reports medians over repeats; writes ``benchmarks/results/data.json`` and
prints a Markdown table.

    python benchmarks/bench_data.py [--repeats 5] [--seconds 2] [--tiny]
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import cv2
import h5py
import numpy as np
from common import parse, save, value_table
from skimage.metrics import structural_similarity

from tactile_lfd.data.episode_io import EpisodeFile, EpisodeWriter, write_episode
from tactile_lfd.data.preprocess import preprocess_episode
from tactile_lfd.data.schema import PreprocessConfig
from tactile_lfd.tactile.features import TactileFeatures
from tactile_lfd.tactile.ssim import SSIMReference
from tactile_lfd.testing.synthetic import synthetic_episode

PAPER = PreprocessConfig(image_size=256, image_median_kernel=5, command_lead=0.0)
CPU = PreprocessConfig(command_lead=0.0)  # as measured before command_lead defaulted to a frame


def median_seconds(fn: Callable[[], object], repeats: int) -> float:
    """Median wall time of ``fn`` over ``repeats`` runs (after one warm-up)."""
    fn()
    samples = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        samples.append(time.perf_counter() - start)
    return statistics.median(samples)


def run(repeats: int, seconds: float) -> dict[str, float]:
    """Every measurement, keyed by name, on one core."""
    os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    cv2.setNumThreads(1)
    episode = synthetic_episode(seconds=seconds, frame_shape=(480, 640))
    left = episode.streams["tactile_left"].value
    right = episode.streams["tactile_right"].value
    n = 2 * len(left)
    raw_mb = 2 * left.nbytes / 1e6
    r: dict[str, float] = {}

    def features(cfg: PreprocessConfig) -> None:
        f = TactileFeatures.from_config(cfg)
        f.batch(left, right)

    r["features_256_fps"] = n / median_seconds(lambda: features(PAPER), repeats)
    r["features_64_fps"] = n / median_seconds(lambda: features(CPU), repeats)
    pipeline = TactileFeatures.from_config(PAPER).pipeline
    r["pipeline_256_fps"] = n / median_seconds(
        lambda: (pipeline.batch(left), pipeline.batch(right)), repeats
    )
    binary = pipeline.batch(left)
    ssim = SSIMReference(binary[0], data_range=255)
    r["ssim_256_fps"] = len(binary) / median_seconds(lambda: ssim(binary), repeats)
    few = binary[:20]
    r["ssim_skimage_256_fps"] = len(few) / median_seconds(
        lambda: [structural_similarity(b, few[0], data_range=255) for b in few], repeats
    )
    with tempfile.TemporaryDirectory() as tmp:
        for compression in ("gzip", "lzf"):
            path = Path(tmp) / f"{compression}.h5"
            r[f"write_{compression}_fps"] = n / median_seconds(
                lambda p=path, c=compression: _write_streaming(p, episode, c), repeats
            )
            r[f"write_{compression}_raw_mb_s"] = r[f"write_{compression}_fps"] * raw_mb / n
            r[f"size_{compression}_ratio"] = raw_mb * 1e6 / path.stat().st_size
            r[f"read_{compression}_fps"] = n / median_seconds(
                lambda p=path: _read_frames(p), repeats
            )
            r[f"preprocess_episode_{compression}_256_fps"] = n / median_seconds(
                lambda p=path: _preprocess(p, PAPER), repeats
            )
        path = write_episode(Path(tmp) / "e.h5", episode, "lzf")
        r["preprocess_episode_lzf_64_fps"] = n / median_seconds(
            lambda: _preprocess(path, CPU), repeats
        )
    return r


def _write_streaming(path: Path, episode, compression: str) -> None:
    """Write as the recorder does: one control step (two frames) at a time."""
    path.unlink(missing_ok=True)
    s = episode.streams
    with EpisodeWriter(path, episode.meta, compression) as writer:
        for name in ("proprio", "command"):
            writer.append(name, s[name].time, s[name].value)
        for k, t in enumerate(s["tactile_left"].time):
            writer.append("tactile_left", t, s["tactile_left"].value[k])
            writer.append("tactile_right", t, s["tactile_right"].value[k])
        writer.commit()


def _read_frames(path: Path) -> None:
    with h5py.File(path) as f:
        for side in ("tactile_left", "tactile_right"):
            frames = f[f"streams/{side}/frames"]
            for start in range(0, len(frames), 64):
                frames[start : start + 64]


def _preprocess(path: Path, cfg: PreprocessConfig) -> None:
    with EpisodeFile(path) as episode:
        preprocess_episode(episode, cfg)


ROWS = (
    ("features_256_fps", "Tactile features 640x480 -> 256 (pipeline + SSIM)", "frames/s"),
    (
        "pipeline_256_fps",
        "  image pipeline only (resize, gray, mask, threshold, median 5)",
        "frames/s",
    ),
    ("ssim_256_fps", "  SSIM vs first frame only (tactile_lfd.tactile.ssim)", "frames/s"),
    ("ssim_skimage_256_fps", "  for scale: skimage structural_similarity", "frames/s"),
    ("features_64_fps", "Tactile features 640x480 -> 64 (CPU default)", "frames/s"),
    (
        "preprocess_episode_gzip_256_fps",
        "Whole episode from file, 256 px, gzip (decode+features+sync)",
        "frames/s",
    ),
    ("preprocess_episode_lzf_256_fps", "Whole episode from file, 256 px, lzf", "frames/s"),
    ("preprocess_episode_lzf_64_fps", "Whole episode from file, 64 px, lzf", "frames/s"),
    ("write_gzip_fps", "Episode write, gzip-4, streaming 640x480 frames", "frames/s"),
    ("write_gzip_raw_mb_s", "  same, raw bytes", "MB/s"),
    ("size_gzip_ratio", "  compression ratio", "x"),
    ("read_gzip_fps", "Episode read, gzip-4, 64-frame slices", "frames/s"),
    ("write_lzf_fps", "Episode write, lzf, streaming 640x480 frames", "frames/s"),
    ("write_lzf_raw_mb_s", "  same, raw bytes", "MB/s"),
    ("size_lzf_ratio", "  compression ratio", "x"),
    ("read_lzf_fps", "Episode read, lzf, 64-frame slices", "frames/s"),
)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--seconds", type=float, default=2.0, help="episode length (60 Hz)")
    args = parse(parser, {"repeats": 1, "seconds": 0.1})
    results = run(args.repeats, args.seconds)
    record = {
        "results": results,
        "repeats": args.repeats,
        "episode_seconds": args.seconds,
        "machine": {"opencv": cv2.__version__, "numpy": np.__version__,
                    "h5py": h5py.__version__, "hdf5": h5py.version.hdf5_version},
    }
    save("data", record, value_table(ROWS, results), args.tiny)


if __name__ == "__main__":
    main()
