"""Does the CAE keep the contact? Linear probes from its latents to the taxels' ground truth.

For each image size ``S`` of ``--sizes``, the real config with ``preprocess.image_size=S``
runs the framework's own stages ``collect, preprocess, train_cae`` (cached as in any job:
the episodes, recorded once at the config's ``tactile.width``/``height``, are shared by
every size; each size has its processed datasets and its CAE). Every tactile frame of the
probed episodes is encoded by that CAE's encoder (:func:`~tactile_lfd.models.latents.
encode_episodes`, the policy's path), and ridge regressions (closed form, the penalty chosen
on validation episodes) map one sensor's flattened latents ``(C * L * L,)`` to what the
simulator knew of that sensor at that frame (the ``taxel_depth_<side>`` stream the collect
stage records, ``collect.record_privileged``, the depths the frame was rendered from):

- ``depth_mm``: the deepest pin's depth;
- ``contact``: the deepest pin deeper than :data:`CONTACT_DEPTH` (a regression on 0/1,
  thresholded at 0.5; scored by balanced accuracy);
- ``pins``: the number of pins deeper than :data:`CONTACT_DEPTH`;
- ``centroid_x_mm``, ``centroid_y_mm``: the depth-weighted centroid of those pins over the
  pin layout (sensor frame, +z through the apex), on contact frames only.

The probe trains on the CAE trials and the training demonstrations and is scored on the
held-out demonstrations (``data.num_heldout_demos``: frames neither the CAE nor the probe
saw, of the task the policy does). Two references are probed the same way: the binary
images block-averaged to 16x16 (:data:`POOLED`) at each size, and the 330 taxel depths
themselves (how linear each target is in the full state).

    python tools/latent_probe.py --out outputs/latent_probe.json -- \
        tactile.width=256 tactile.height=256 data.num_cae_trials=10 encoder.max_epochs=1
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.linalg
import torch
from omegaconf import DictConfig

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tactile_lfd.config import compose  # noqa: E402
from tactile_lfd.data.atomic import write_json_atomic  # noqa: E402
from tactile_lfd.data.dataset import Dataset  # noqa: E402
from tactile_lfd.data.episode_io import EpisodeFile  # noqa: E402
from tactile_lfd.data.layout import dataset_dirs, demo_names  # noqa: E402
from tactile_lfd.data.processed import ProcessedEpisode, load_processed  # noqa: E402
from tactile_lfd.data.sync import nearest_indices  # noqa: E402
from tactile_lfd.models.factory import load_encoder  # noqa: E402
from tactile_lfd.models.latents import encode_episodes  # noqa: E402
from tactile_lfd.sim.scene import SIDES  # noqa: E402
from tactile_lfd.study.pipeline import run_stages  # noqa: E402
from tactile_lfd.tactile.mjcf import pin_layout  # noqa: E402

CONTACT_DEPTH = 3e-4
"""A pin deeper than this (m) is in contact (the expert's ``touch_depth`` is 0.45 mm)."""
POOLED = 16
"""Side of the block-averaged binary images of the pixel reference."""
STAGES = "stage=[collect,preprocess,train_cae]"
REGRESSIONS = ("depth_mm", "pins", "centroid_x_mm", "centroid_y_mm")
ON_CONTACT = ("centroid_x_mm", "centroid_y_mm")
"""Targets defined on contact frames only."""
LAMBDAS = tuple(10.0 ** k for k in range(-3, 4))
"""Ridge penalties tried, times the number of training samples (standardised features)."""


@dataclass(frozen=True)
class Frames:
    """The frames of a set of episodes, one row per (frame, sensor): left, right, left, ...

    Attributes:
        episode: ``(N,)`` int, the index of each row's episode in ``names``.
        names: The episodes' names.
        images: ``(N, S, S)`` uint8 binary images in ``{0, 1}``.
        depths: ``(N, P)`` float64 taxel depths (m) at the frame.
    """

    episode: np.ndarray
    names: list[str]
    images: np.ndarray
    depths: np.ndarray


def size_config(size: int, overrides: Sequence[str] = ()) -> DictConfig:
    """The real config at ``preprocess.image_size=size`` running collect .. train_cae.

    Raises:
        ValueError: From the config's validation, naming ``preprocess.image_size`` if the
            CAE cannot take that size.
    """
    return compose([*overrides, f"preprocess.image_size={size}", STAGES])


def frame_depths(raw: Path, episode: ProcessedEpisode) -> np.ndarray:
    """The taxel depths ``(T, 2, P)`` (m) of ``episode``'s frames, left then right.

    Read from the recorded episode ``raw``: its ``taxel_depth_<side>`` streams, sampled with
    the tactile frames (the depths each frame was rendered from), at the processed frames'
    times (the preprocessing takes each sensor's nearest frame).

    Raises:
        ValueError: Naming the file and ``collect.record_privileged`` if it lacks the
            streams, or if a stream has no sample at a frame's time.
    """
    with EpisodeFile(raw) as recorded:
        out = []
        for side in SIDES:
            name = f"taxel_depth_{side}"
            if name not in recorded.stream_names:
                raise ValueError(f"{raw} has no {name!r} stream: collect it with "
                                 "collect.record_privileged=true")
            times = recorded.time(name)
            index = nearest_indices(times, episode.time)
            if not np.allclose(times[index], episode.time, rtol=0, atol=1e-6):
                raise ValueError(f"{raw}: {name!r} has no sample at some frame times")
            out.append(recorded.read(name)[index])
    return np.stack(out, axis=1)


def load_frames(cfg: DictConfig, processed: Path, names: Sequence[str], stride: int) -> Frames:
    """Both sensors' frames of the episodes ``names`` of a processed dataset, every ``stride``-th.

    Raises:
        ValueError: If the processed dataset lacks one of ``names``.
    """
    by_name = {e.name: e for e in load_processed(processed) if e.name in names}
    missing = [n for n in names if n not in by_name]
    if missing:
        raise ValueError(f"{processed} lacks the episodes {missing}")
    raw_dirs = dict(zip(("demo", "cae_trial"), dataset_dirs(cfg), strict=True))
    episode, images, depths = [], [], []
    for i, name in enumerate(names):
        e = by_name[name]
        rows = slice(None, None, stride)
        images.append(e.tactile[rows].reshape(-1, *e.tactile.shape[2:]))
        depths.append(frame_depths(Dataset(raw_dirs[e.kind]).path(name), e)[rows].reshape(
            len(images[-1]), -1))
        episode.append(np.full(len(images[-1]), i))
    return Frames(np.concatenate(episode), list(names), np.concatenate(images),
                  np.concatenate(depths))


def encode(encoder: torch.nn.Module, images: np.ndarray) -> np.ndarray:
    """Flattened latents ``(N, C * L * L)`` float32 of the rows of :class:`Frames`.

    Its ``images`` ``(N, S, S)`` are frames' (left, right) pairs in turn, encoded as one
    episode by :func:`~tactile_lfd.models.latents.encode_episodes` (the policy's path).
    """
    pairs = images.reshape(-1, 2, *images.shape[1:])
    episode = ProcessedEpisode("probe", "demo", np.arange(len(pairs), dtype=float), pairs,
                               *(np.zeros((len(pairs), k), np.float32) for k in (2, 12, 12)))
    return encode_episodes(encoder, [episode])[0].reshape(len(images), -1)


def pooled(images: np.ndarray, side: int = POOLED) -> np.ndarray:
    """Binary images ``(N, S, S)`` block-averaged to ``(N, side * side)`` float32."""
    n, size = len(images), images.shape[-1]
    block = size // side
    if block * side != size:
        raise ValueError(f"image size {size} is not a multiple of {side}")
    return images.reshape(n, side, block, side, block).mean(axis=(2, 4), dtype=np.float32) \
        .reshape(n, -1)


def targets(depths: np.ndarray, positions: np.ndarray) -> dict[str, np.ndarray]:
    """The probed targets of taxel depths ``(N, P)`` (m) on pins at ``positions`` ``(P, 3)`` (m).

    Returns:
        Each target ``(N,)`` float64 by name (see the module docstring); the centroids are
        NaN on frames without contact.
    """
    touching = depths > CONTACT_DEPTH
    weights = np.where(touching, depths, 0.0)
    total = weights.sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        centroid = weights @ positions[:, :2] / total[:, None] * 1e3
    contact = touching.any(axis=1)
    centroid[~contact] = np.nan
    return {"depth_mm": depths.max(axis=1) * 1e3, "contact": contact.astype(float),
            "pins": touching.sum(axis=1).astype(float),
            "centroid_x_mm": centroid[:, 0], "centroid_y_mm": centroid[:, 1]}


def ridge(
    x: np.ndarray, y: np.ndarray, fit: np.ndarray, val: np.ndarray,
    lambdas: Sequence[float] = LAMBDAS,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Ridge regressions of each column of ``y`` on ``x``, the penalty chosen on ``val``.

    The features are standardised on the rows ``fit | val``; for each column the penalty
    (``lambdas`` times the number of rows) with the best R^2 on the rows ``val`` (fitted on
    ``fit``) is refitted on ``fit | val``.

    Args:
        x: ``(N, D)`` features.
        y: ``(N, K)`` targets.
        fit: ``(N,)`` bool, the rows fitted while choosing the penalty.
        val: ``(N,)`` bool, the rows it is chosen on (disjoint from ``fit``).
        lambdas: Relative penalties tried.

    Returns:
        The weights ``(D, K)`` and intercepts ``(K,)`` on the raw features (predict
        ``x @ w + b``), and the relative penalty chosen per column ``(K,)``.
    """
    train = fit | val
    mean = x[train].mean(axis=0, dtype=np.float64)
    std = x[train].std(axis=0, dtype=np.float64)
    std[std == 0] = 1.0
    z = ((x - mean) / std).astype(np.float32)
    y_mean = y[train].mean(axis=0)

    def moments(rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return (z[rows].T @ z[rows]).astype(np.float64), z[rows].T.astype(np.float64) @ (
            y[rows] - y_mean)

    def solve(gram: np.ndarray, zy: np.ndarray, lam: float) -> np.ndarray:
        penalised = gram + lam * np.eye(len(gram))
        return scipy.linalg.solve(penalised, zy, assume_a="pos")

    gram_fit, zy_fit = moments(fit)
    gram_val, zy_val = moments(val)
    n = int(train.sum())
    scores = np.array([r2(y[val], z[val] @ solve(gram_fit, zy_fit, lam * n) + y_mean)
                       for lam in lambdas])
    best = np.asarray(lambdas)[np.nanargmax(np.nan_to_num(scores, nan=-np.inf), axis=0)]
    gram, zy = gram_fit + gram_val, zy_fit + zy_val
    w = np.stack([solve(gram, zy[:, k], lam * n) for k, lam in enumerate(best)], axis=1)
    w /= std[:, None]
    return w, y_mean - mean @ w, best


def r2(y: np.ndarray, prediction: np.ndarray) -> np.ndarray:
    """Coefficient of determination per column of ``y`` ``(N, K)`` (NaN for a constant one)."""
    residual = ((y - prediction) ** 2).sum(axis=0)
    total = ((y - y.mean(axis=0)) ** 2).sum(axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(total > 0, 1 - residual / total, np.nan)


def balanced_accuracy(truth: np.ndarray, predicted: np.ndarray) -> float:
    """Mean of the recalls of both classes of boolean ``truth`` (NaN if one is absent)."""
    recalls = [np.mean(predicted[truth == c] == c) for c in (False, True) if (truth == c).any()]
    return float(np.mean(recalls)) if len(recalls) == 2 else float("nan")


def probe(
    features: np.ndarray, truth: dict[str, np.ndarray], fit: np.ndarray, val: np.ndarray,
    test: np.ndarray,
) -> dict[str, float]:
    """Fit the probes of every target on ``fit``/``val`` rows, score them on ``test`` rows.

    Args:
        features: ``(N, D)``.
        truth: The :func:`targets`, each ``(N,)``.
        fit: ``(N,)`` bool, the rows fitted while choosing the penalties.
        val: ``(N,)`` bool, the rows the penalties are chosen on.
        test: ``(N,)`` bool, the rows scored (other episodes than ``fit`` and ``val``).

    Returns:
        ``R^2`` of each of :data:`REGRESSIONS` and ``contact_balanced_accuracy`` on ``test``.
    """
    out: dict[str, float] = {}
    everywhere = [k for k in (*REGRESSIONS, "contact") if k not in ON_CONTACT]
    on_contact = truth["contact"] > 0
    for keys, rows in ((everywhere, np.ones(len(features), bool)), (ON_CONTACT, on_contact)):
        y = np.stack([truth[k] for k in keys], axis=1)
        w, b, _ = ridge(features, np.nan_to_num(y), fit & rows, val & rows)
        held = test & rows
        prediction = features[held] @ w + b
        for k, score in zip(keys, r2(y[held], prediction), strict=True):
            out[k] = float(score)
        if "contact" in keys:
            guess = prediction[:, keys.index("contact")] > 0.5
            out.pop("contact")
            out["contact_balanced_accuracy"] = balanced_accuracy(on_contact[held], guess)
    return out


def split(cfg: DictConfig, frames: Frames) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rows fitted, validating the penalty (every 5th training episode from the 3rd), tested.

    The held-out demonstrations (:func:`~tactile_lfd.data.layout.demo_names`) are tested;
    the other episodes train the probe.
    """
    heldout = set(demo_names(cfg)["heldout"])
    tested = np.array([n in heldout for n in frames.names])
    trained = np.flatnonzero(~tested)
    validating = np.zeros(len(frames.names), bool)
    validating[trained[2::5]] = True
    if not tested.any() or not validating.any() or len(trained) < 2:
        raise ValueError(f"the probe needs held-out demos (data.num_heldout_demos) and two "
                         f"other episodes; got {frames.names}")
    by_row = frames.episode
    return ~tested[by_row] & ~validating[by_row], validating[by_row], tested[by_row]


def probe_size(cfg: DictConfig, run_dir: Path, stride: int) -> dict:
    """Run the stages at ``cfg``'s size and probe its latents and pixels (see the module)."""
    start = time.perf_counter()
    results = run_stages(cfg, run_dir)
    stages_s = time.perf_counter() - start
    names = demo_names(cfg)
    cae_trials = [f"cae_{i:04d}" for i in range(cfg.data.num_cae_trials)]
    parts = []
    for dataset, episodes in (("cae_trials", cae_trials),
                              ("demos", [*names["train"], *names["heldout"]])):
        if episodes:
            parts.append(load_frames(cfg, Path(results["preprocess"][dataset]["path"]),
                                     episodes, stride))
    frames = Frames(np.concatenate([p.episode + sum(len(q.names) for q in parts[:i])
                                    for i, p in enumerate(parts)]),
                    [n for p in parts for n in p.names],
                    np.concatenate([p.images for p in parts]),
                    np.concatenate([p.depths for p in parts]))
    encoder = load_encoder(cfg, results["cae"]["checkpoint"])
    latents = encode(encoder, frames.images)
    truth = targets(frames.depths, pin_layout(cfg.tactile).positions)
    rows = split(cfg, frames)
    features = {"latents": latents, f"pixels_{POOLED}": pooled(frames.images),
                "taxel_depths": frames.depths.astype(np.float32)}
    scores = {name: probe(x, truth, *rows) for name, x in features.items()}
    test = rows[2]
    return {
        "size": int(cfg.preprocess.image_size),
        "latent_shape": list(encoder.latent_shape),
        "cae": {k: results["cae"].get(k) for k in ("val_mse", "val_ssim", "key")},
        "stage_seconds": {k: round(v["seconds"], 1) for k, v in results["stages"].items()},
        "seconds": {"stages": round(stages_s, 1),
                    "probe": round(time.perf_counter() - start - stages_s, 1)},
        "rows": {"train": int(rows[0].sum() + rows[1].sum()), "test": int(test.sum()),
                 "test_contact_fraction": round(float(truth["contact"][test].mean()), 3)},
        "test_episodes": sorted({frames.names[i] for i in frames.episode[test]}),
        "probes": scores,
    }


COLUMNS = ("depth_mm", "contact_balanced_accuracy", "pins", "centroid_x_mm", "centroid_y_mm")


def table(rows: Sequence[dict]) -> str:
    """A Markdown table of :func:`probe_size`'s results, one line per size and features."""
    head = ("| size | features | R^2 depth | bal. acc. contact | R^2 pins in contact | "
            "R^2 centroid x | R^2 centroid y |")
    lines = [head, "|" + "---|" * 7]
    for row in rows:
        for name, scores in row["probes"].items():
            if name == "taxel_depths" and row is not rows[0]:
                continue  # the same ground truth at every size
            size = "any" if name == "taxel_depths" else f"{row['size']} px"
            cells = " | ".join(f"{scores[c]:.3f}" for c in COLUMNS)
            lines.append(f"| {size} | {name} | {cells} |")
    return "\n".join(lines)


def main() -> None:
    """Probe each size of ``--sizes``; print the table, write the JSON."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[64, 128, 256])
    parser.add_argument("--stride", type=int, default=2, help="probe every n-th frame")
    parser.add_argument("--out", type=Path, default=Path("outputs/latent_probe.json"))
    parser.add_argument("--run-dir", type=Path, default=Path("outputs/latent_probe"))
    parser.add_argument("overrides", nargs="*")
    args = parser.parse_args()
    configs = [size_config(size, args.overrides) for size in args.sizes]  # all fail first
    rows = []
    for cfg in configs:
        rows.append(probe_size(cfg, args.run_dir / f"size_{cfg.preprocess.image_size}",
                               args.stride))
        print(json.dumps({k: rows[-1][k] for k in ("size", "seconds", "stage_seconds")}),
              flush=True)
    write_json_atomic(args.out, {"overrides": args.overrides, "stride": args.stride,
                                 "contact_depth_m": CONTACT_DEPTH, "sizes": rows})
    print(table(rows))


if __name__ == "__main__":
    main()
