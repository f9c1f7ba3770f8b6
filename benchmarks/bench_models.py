"""Benchmark of the models: CAE and BC training throughput, Lightning vs a bare PyTorch loop.

For each configuration the same model, data loader and optimizer are trained for the same
number of steps by a bare loop (forward, loss, backward, step) and by ``pl.Trainer``; the
throughput of each counts the steps after a warm-up. CAE: the config's encoder (default
``cae``, the paper's) on toy pin images of 64, 128 and 256 px, batch 32. BC: the config's
network (tile fusion + conv_fcn head, action chunks of ``policy.chunk`` frames) on random
inputs of the shapes it trains on (the encoder's latents, chunks of commands), at the
config's batch size (64) and 4x it. Peak memory is the resident set size's rise during the
case, both loops (CPU), or ``torch.cuda.max_memory_allocated`` (GPU).
Writes ``benchmarks/results/models.json`` and ``models.md`` and prints the table.

    python benchmarks/bench_models.py [--threads 2] [--encoder cae] [--sizes 64 128 256]
        [--repeats 3] [override ...] [--tiny]

Overrides are Hydra's, e.g. ``policy.chunk=1`` (the paper's one-frame head); ``--sizes``
with no size runs the BC cases only.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

import pytorch_lightning as pl
import torch
from common import parse, save
from hydra.utils import instantiate
from omegaconf import DictConfig
from torch.utils.data import DataLoader

from tactile_lfd.config import compose
from tactile_lfd.models.bc_net import ACTION_DIM, PROPRIO_DIM, build_bc_net
from tactile_lfd.models.datamodules import EpochShuffle, StateActionPairs, TactileFrames
from tactile_lfd.models.modules import BCModule, CAEModule, StageModule
from tactile_lfd.testing.toy_data import toy_episodes

WARMUP = 2
TINY_ARGS = {"encoder": "cae_small", "sizes": [32], "repeats": 1,
             "overrides": ["preprocess.image_size=32", "policy.batch_size=4"]}
"""``--tiny``: the small CAE at 32 px; BC batches of 4 and 16."""


class PeakMemory:
    """Peak resident-set rise (MiB) on the CPU, peak allocation on CUDA, while active."""

    def __init__(self, device: torch.device) -> None:
        self.device, self.peak, self._stop = device, 0.0, threading.Event()

    @staticmethod
    def _rss() -> float:
        with open("/proc/self/statm") as f:
            return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20

    @contextmanager
    def track(self) -> Iterator[PeakMemory]:
        if self.device.type == "cuda":
            torch.cuda.reset_peak_memory_stats()
            yield self
            self.peak = torch.cuda.max_memory_allocated() / 2**20
            return
        start = self._rss()
        top = [start]

        def sample() -> None:
            while not self._stop.wait(0.005):
                top[0] = max(top[0], self._rss())

        thread = threading.Thread(target=sample, daemon=True)
        thread.start()
        yield self
        self._stop.set()
        thread.join()
        self.peak = max(top[0], self._rss()) - start


class StepClock(pl.Callback):
    """Time from the end of the warm-up steps to the end of the last step."""

    def __init__(self) -> None:
        self.start = self.end = 0.0

    def on_train_batch_end(self, trainer: pl.Trainer, *args: object) -> None:
        now = time.perf_counter()
        if trainer.global_step == WARMUP:
            self.start = now
        self.end = now


def bare_loop(module: StageModule, loader: DataLoader, steps: int, device: torch.device) -> float:
    """Seconds per step after the warm-up of a plain PyTorch loop over ``module``."""
    module.to(device).train()
    optimizer = module.configure_optimizers()
    batches = iter(loader)
    start = 0.0
    for step in range(WARMUP + steps):
        if step == WARMUP:
            start = time.perf_counter()
        batch = next(batches)
        batch = (
            {k: v.to(device) for k, v in batch.items()}
            if isinstance(batch, dict)
            else batch.to(device)
        )
        optimizer.zero_grad()
        module.training_step(batch, step).backward()
        optimizer.step()
    if device.type == "cuda":
        torch.cuda.synchronize()
    return (time.perf_counter() - start) / steps


def lightning_loop(
    module: StageModule,
    loader: DataLoader,
    steps: int,
    device: torch.device,
    tmp: Path,
    precision: str | int = 32,
) -> float:
    """Seconds per step after the warm-up of ``pl.Trainer.fit`` on the same module."""
    clock = StepClock()
    trainer = pl.Trainer(
        accelerator=device.type,
        devices=1,
        precision=precision,
        max_steps=WARMUP + steps,
        logger=False,
        enable_checkpointing=False,
        enable_progress_bar=False,
        enable_model_summary=False,
        limit_val_batches=0,
        num_sanity_val_steps=0,
        callbacks=[clock],
        default_root_dir=tmp,
    )
    trainer.fit(module, train_dataloaders=loader)
    return (clock.end - clock.start) / steps


def compare(
    make_module: Callable[[], StageModule],
    loader: DataLoader,
    steps: int,
    batch: int,
    device: torch.device,
    repeats: int,
) -> dict[str, float]:
    """Bare and Lightning throughput (samples/s) of fresh modules, and the overhead.

    The two loops alternate ``repeats`` times; each keeps its fastest run (the machine is
    shared, so slower runs measure the neighbours).
    """
    tracker = PeakMemory(device)
    bare = lightning = float("inf")
    with tracker.track(), tempfile.TemporaryDirectory() as tmp:
        for _ in range(repeats):
            torch.manual_seed(0)
            bare = min(bare, bare_loop(make_module(), loader, steps, device))
            torch.manual_seed(0)
            lightning = min(
                lightning, lightning_loop(make_module(), loader, steps, device, Path(tmp))
            )
    return {
        "bare_per_s": batch / bare,
        "lightning_per_s": batch / lightning,
        "overhead_pct": 100 * (lightning / bare - 1),
        "peak_mib": tracker.peak,
    }


def cae_case(cfg: DictConfig, size: int, device: torch.device, repeats: int) -> dict[str, float]:
    """CAE training on toy pin images of ``size`` px (batch 32)."""
    steps = max(3, 8 * 64 // size)
    # 2 trials x 2 sensors x frames >= 32 images per step
    frames = TactileFrames(
        toy_episodes(demos=0, cae_trials=2, frames=8 * (WARMUP + steps) + 1, size=size)
    )
    loader = DataLoader(frames, batch_size=32, sampler=EpochShuffle(len(frames), 0))

    def make() -> CAEModule:
        net = instantiate(cfg.encoder.net, input_size=size)
        return CAEModule(net, instantiate(cfg.encoder.optimizer))

    return compare(make, loader, steps, 32, device, repeats)


def bc_arrays(cfg: DictConfig, n: int) -> dict[str, torch.Tensor]:
    """``n`` random BC samples in the shapes ``cfg``'s network trains on.

    Latents of both sensors in the shape of ``cfg.encoder``'s, and for each sample the
    commands of a chunk of ``cfg.policy.chunk`` frames, as ``DemoDataModule`` gives them.
    """
    latent_shape = instantiate(cfg.encoder.net).latent_shape
    return {
        "latents": torch.randn(n, 2, *latent_shape),
        "ssim": torch.rand(n, 2),
        "proprio": torch.randn(n, PROPRIO_DIM),
        "action": torch.randn(n, cfg.policy.chunk, ACTION_DIM),
    }


def bc_case(cfg: DictConfig, batch: int, device: torch.device, repeats: int) -> dict[str, float]:
    """BC training of ``cfg``'s network on random inputs (short steps: twice the repeats)."""
    n = batch * 48
    data = StateActionPairs(bc_arrays(cfg, n))
    loader = DataLoader(data, batch_size=batch, sampler=EpochShuffle(n, 0))

    def make() -> BCModule:
        net = build_bc_net(cfg, data.arrays["latents"].shape[2:])
        net.fit_normalizers(data.arrays)
        return BCModule(net, instantiate(cfg.policy.optimizer), cfg.policy.lambda_rel)

    return compare(make, loader, 40, batch, device, 2 * repeats)


def markdown(rows: dict[str, dict[str, float]], unit: dict[str, str]) -> str:
    lines = [
        "| case | bare PyTorch | Lightning | overhead | peak memory |",
        "|---|---|---|---|---|",
    ]
    for name, r in rows.items():
        lines.append(
            f"| {name} | {r['bare_per_s']:.1f} {unit[name]}/s | "
            f"{r['lightning_per_s']:.1f} {unit[name]}/s | {r['overhead_pct']:+.1f}% | "
            f"{r['peak_mib']:.0f} MiB |"
        )
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--encoder", default="cae")
    parser.add_argument("--sizes", type=int, nargs="*", default=[64, 128, 256],
                        help="CAE image sizes (none: no CAE case)")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("overrides", nargs="*", help="Hydra overrides, e.g. policy.chunk=1")
    args = parse(parser, TINY_ARGS)
    torch.set_num_threads(args.threads)
    device = torch.device("cuda" if torch.cuda.is_available() else "cpu")
    cfg = compose([f"encoder={args.encoder}", *args.overrides])
    load_before = os.getloadavg()[0]
    rows = {f"cae {args.encoder} {s}px": cae_case(cfg, s, device, args.repeats) for s in args.sizes}
    network = f"{cfg.fusion.name}+{cfg.policy.name} chunk {cfg.policy.chunk}"
    for batch in (cfg.policy.batch_size, 4 * cfg.policy.batch_size):
        rows[f"bc {network} b{batch}"] = bc_case(cfg, batch, device, args.repeats)
    unit = {name: "img" if name.startswith("cae") else "samples" for name in rows}
    table = markdown(rows, unit)
    load = (load_before, os.getloadavg()[0])
    payload = {
        "device": str(device),
        "load_average_1min": {"start": load[0], "end": load[1]},
        "threads": args.threads,
        "repeats": args.repeats,
        "overrides": args.overrides,
        "torch": torch.__version__,
        "lightning": pl.__version__,
        "cases": rows,
    }
    save("models", payload, f"Training throughput on {device}, {args.threads} threads:\n\n{table}",
         args.tiny)


if __name__ == "__main__":
    main()
