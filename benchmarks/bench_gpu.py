"""Benchmark of ``experiment=paper`` on a GPU: CAE images/s, BC samples/s and one
evaluation's episodes/min, in under 8 minutes.

Each figure comes from the config's own trainer (``trainer=gpu``: one GPU, mixed
precision) and loaders (``train.num_workers`` persistent workers, batches pinned on a GPU
by ``train.pin_memory``): CAE training on toy pin images at ``preprocess.image_size``
(256 px) and ``encoder.batch_size``; BC training on random inputs of the shapes the
network trains on (``bench_models.bc_arrays``) at ``policy.batch_size``; and one
evaluation (``initial_pose``, ``--episodes`` episodes of ``--time-limit`` s, no videos) of
a policy that holds the home pose (``bench_eval``), on ``eval.workers`` roll-out workers
(``null``: one per core, as the evaluation's own rule has it).
The training rates count the steps after a warm-up; ``episodes/min`` is over the
evaluation's wall time, workers' start included.
Writes ``benchmarks/results/gpu.json`` and ``gpu.md`` and prints the table.

    python benchmarks/bench_gpu.py [--cae-steps 200] [--bc-steps 300] [--episodes 16]
        [--time-limit 3] [override ...] [--tiny]

Overrides are Hydra's (default ``experiment=paper``), e.g. ``trainer.precision=bf16-mixed``
or ``eval.workers=8``; ``--tiny`` runs every part in seconds on the CPU (the small CAE at
32 px, ``trainer=cpu``), as CI does.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import torch  # noqa: E402
from bench_eval import evaluation as timed_evaluation
from bench_eval import holding_policy
from bench_models import bc_arrays, lightning_loop
from common import parse, save
from hydra.utils import instantiate  # noqa: E402
from omegaconf import DictConfig  # noqa: E402
from torch.utils.data import DataLoader  # noqa: E402

from tactile_lfd.config import compose  # noqa: E402
from tactile_lfd.evaluation.runner import episode_seconds, episode_workers  # noqa: E402
from tactile_lfd.models.bc_net import build_bc_net  # noqa: E402
from tactile_lfd.models.datamodules import (  # noqa: E402
    EpochShuffle,
    StateActionPairs,
    TactileFramesDataModule,
    pinned,
)
from tactile_lfd.models.modules import BCModule, CAEModule, StageModule  # noqa: E402
from tactile_lfd.testing.toy_data import toy_episodes  # noqa: E402

TINY_ARGS = {
    "cae_steps": 2,
    "bc_steps": 2,
    "episodes": 1,
    "time_limit": 0.2,
    "overrides": [
        "encoder=cae_small",
        "preprocess.image_size=32",
        "trainer=cpu",
        "eval.workers=1",
        "encoder.batch_size=4",
        "policy.batch_size=4",
    ],
}
"""``--tiny``: the default (quick) scale, the small CAE at 32 px, batches of 4, the CPU."""
ROWS = [
    ("cae_images_per_s", "CAE training", "img/s"),
    ("bc_samples_per_s", "BC training", "samples/s"),
    ("eval_episodes_per_min", "evaluation (wall, workers' start included)", "episodes/min"),
    ("total_s", "whole benchmark (after imports)", "s"),
]


def fit_rate(cfg: DictConfig, module: StageModule, loader: DataLoader, steps: int) -> float:
    """Steps per second of ``cfg.trainer``'s accelerator and precision, after a warm-up."""
    device = torch.device("cuda" if cfg.trainer.accelerator in ("gpu", "cuda") else "cpu")
    with tempfile.TemporaryDirectory() as tmp:
        seconds = lightning_loop(module, loader, steps, device, Path(tmp), cfg.trainer.precision)
    return 1.0 / seconds


def cae_rate(cfg: DictConfig, steps: int) -> float:
    """CAE training images/s on 256 images of toy pins at the config's size (epochs repeat)."""
    trials = toy_episodes(demos=0, cae_trials=3, frames=64, size=cfg.preprocess.image_size)
    data = TactileFramesDataModule(
        trials,
        cfg.encoder.split,
        cfg.encoder.batch_size,
        cfg.train.num_workers,
        pin_memory=pinned(cfg.train.pin_memory, cfg.trainer.accelerator),
    )
    module = CAEModule(instantiate(cfg.encoder.net), instantiate(cfg.encoder.optimizer))
    return cfg.encoder.batch_size * fit_rate(cfg, module, data.train_dataloader(), steps)


def bc_rate(cfg: DictConfig, steps: int) -> float:
    """BC training samples/s on random inputs of the network's shapes."""
    batch, n = cfg.policy.batch_size, 16 * cfg.policy.batch_size
    data = StateActionPairs(bc_arrays(cfg, n))
    loader = DataLoader(
        data,
        batch_size=batch,
        sampler=EpochShuffle(n, 0),
        num_workers=cfg.train.num_workers,
        persistent_workers=cfg.train.num_workers > 0,
        pin_memory=pinned(cfg.train.pin_memory, cfg.trainer.accelerator),
    )
    net = build_bc_net(cfg, data.arrays["latents"].shape[2:])
    net.fit_normalizers(data.arrays)
    module = BCModule(net, instantiate(cfg.policy.optimizer), cfg.policy.lambda_rel)
    return batch * fit_rate(cfg, module, loader, steps)


def markdown(title: str, results: dict[str, float]) -> str:
    lines = [title, "", "| measurement | value | unit |", "|---|---:|---|"]
    lines += [f"| {label} | {results[key]:,.1f} | {unit} |" for key, label, unit in ROWS]
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cae-steps", type=int, default=200)
    parser.add_argument("--bc-steps", type=int, default=300)
    parser.add_argument("--episodes", type=int, default=16)
    parser.add_argument("--time-limit", type=float, default=3.0)
    parser.add_argument(
        "overrides",
        nargs="*",
        default=["experiment=paper"],
        help="Hydra overrides (default experiment=paper)",
    )
    args = parse(parser, TINY_ARGS)
    start, load_before = time.perf_counter(), os.getloadavg()[0]
    cfg = compose(
        [
            *args.overrides,
            "eval.protocols=[initial_pose]",
            f"eval.time_limit={args.time_limit}",
            "eval.video.per_protocol=0",
            "eval.progress=false",
        ]
    )
    # first, before training initialises CUDA in this process (the workers are forked)
    workers = episode_workers(cfg.eval.workers, args.episodes, args.episodes * episode_seconds(cfg))
    cfg.eval.episodes = args.episodes
    evaluation = timed_evaluation(cfg, holding_policy(cfg), workers, keep=True)
    evaluation["workers"] = workers
    evaluation["episodes_per_min_wall"] = 60.0 * len(evaluation["episodes"]) / evaluation["wall_s"]
    results = {
        "cae_images_per_s": cae_rate(cfg, args.cae_steps),
        "bc_samples_per_s": bc_rate(cfg, args.bc_steps),
        "eval_episodes_per_min": evaluation["episodes_per_min_wall"],
    }
    results["total_s"] = time.perf_counter() - start
    device = torch.cuda.get_device_name() if torch.cuda.is_available() else "cpu"
    payload = {
        "device": device,
        "overrides": args.overrides,
        "precision": str(cfg.trainer.precision),
        "image_size": cfg.preprocess.image_size,
        "batch_sizes": {"cae": cfg.encoder.batch_size, "bc": cfg.policy.batch_size},
        "loaders": {
            "num_workers": cfg.train.num_workers,
            "pin_memory": pinned(cfg.train.pin_memory, cfg.trainer.accelerator),
        },
        "evaluation": evaluation,
        "load_average_1min": {"start": load_before, "end": os.getloadavg()[0]},
        "torch": torch.__version__,
        "results": results,
    }
    title = (
        f"{' '.join(args.overrides)} on {device} ({cfg.trainer.precision}, "
        f"{cfg.preprocess.image_size} px, batches {cfg.encoder.batch_size} / "
        f"{cfg.policy.batch_size}, evaluation workers: {evaluation['workers']}):"
    )
    save("gpu", payload, markdown(title, results), args.tiny)


if __name__ == "__main__":
    main()
