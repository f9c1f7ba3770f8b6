"""Before any stage runs: does each training batch fit the machine, is its GPU there.

A batch too large for the memory would otherwise fail (or swap for hours) only once
training starts, after the demonstrations and CAE trials have been simulated.
:func:`check_batch_memory` estimates the activation memory of one training batch of each
network a selected stage trains, and compares it with the memory available where it
trains (the free GPU memory with a CUDA trainer, else the available RAM); a trainer that
names a GPU on a machine without one fails too.

The estimate is the sum of the outputs of every layer (and the input) for one sample,
float32, times the batch size: backpropagation keeps them all. It is found by running the
network once on the ``meta`` device (no memory, no arithmetic). For the paper's CAE at
256 px and batch 32 it gives 432 MiB; ``benchmarks/bench_models.py`` measures a peak of
388 MiB for that case (CPU).
"""

from __future__ import annotations

import logging
import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import torch
from hydra.utils import instantiate
from omegaconf import DictConfig
from torch import nn

from tactile_lfd.models.bc_net import ACTION_DIM, PROPRIO_DIM, build_bc_net

log = logging.getLogger(__name__)

WARN_FRACTION = 0.5
"""A batch estimated above this share of the available memory is logged as a warning."""
FLOAT_BYTES = 4


class BatchMemoryError(ValueError):
    """A training batch is estimated not to fit in memory; names the key and the stage."""

    def __init__(self, stage: str, message: str) -> None:
        super().__init__(message)
        self.stage = stage


@dataclass(frozen=True)
class BatchEstimate:
    """One stage's training batch: the key that sets it and its estimated memory."""

    stage: str
    key: str
    batch_size: int
    sample_bytes: int

    @property
    def bytes(self) -> int:
        """The whole batch's activation memory (estimate)."""
        return self.batch_size * self.sample_bytes


def activation_bytes(net: nn.Module, *inputs: torch.Tensor) -> int:
    """Bytes of float32 activations of ``net(*inputs)``: its inputs and every leaf's output.

    Args:
        net: A network on the ``meta`` device.
        *inputs: Its inputs for one sample (batch 1), on the ``meta`` device.
    """
    total = [sum(x.numel() for x in inputs)]

    def count(_module: nn.Module, _args: object, output: torch.Tensor) -> None:
        total[0] += output.numel()

    hooks = [m.register_forward_hook(count) for m in net.modules() if not list(m.children())]
    try:
        net(*inputs)
    finally:
        for hook in hooks:
            hook.remove()
    return FLOAT_BYTES * total[0]


def training_batches(cfg: DictConfig, stages: Sequence[str]) -> list[BatchEstimate]:
    """The estimates of the batches ``stages`` train: the CAE's, the BC network's."""
    estimates = []
    with torch.device("meta"):
        cae = instantiate(cfg.encoder.net)
        if "train_cae" in stages:
            size = cae.input_size
            sample = activation_bytes(cae, torch.empty(1, 1, size, size))
            estimates.append(
                BatchEstimate("train_cae", "encoder.batch_size", cfg.encoder.batch_size, sample)
            )
        if {"train_bc", "dagger"} & set(stages):
            bc = build_bc_net(cfg, cae.latent_shape)
            latents = torch.empty(1, 2, *cae.latent_shape) if bc.uses_tactile else torch.empty(1, 0)
            inputs = (latents, torch.empty(1, 2), torch.empty(1, PROPRIO_DIM))
            sample = activation_bytes(bc, *inputs) + FLOAT_BYTES * cfg.policy.chunk * ACTION_DIM
            stage = "train_bc" if "train_bc" in stages else "dagger"
            estimates.append(
                BatchEstimate(stage, "policy.batch_size", cfg.policy.batch_size, sample)
            )
    return estimates


def available_memory(accelerator: str) -> tuple[int | None, str]:
    """Bytes free where a trainer of ``accelerator`` trains, and the name of that memory.

    The free memory of the current CUDA device for ``gpu``/``cuda`` (and ``auto`` where
    CUDA is available), else the RAM the kernel reports available (``None`` where it
    reports none).
    """
    if accelerator in ("gpu", "cuda", "auto") and torch.cuda.is_available():
        return torch.cuda.mem_get_info()[0], f"GPU memory ({torch.cuda.get_device_name()})"
    meminfo = Path("/proc/meminfo")
    if meminfo.is_file():
        for line in meminfo.read_text().splitlines():
            if line.startswith("MemAvailable:"):
                return int(line.split()[1]) * 1024, "RAM"
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"), "RAM"
    except (ValueError, OSError):
        return None, "RAM"


def check_batch_memory(cfg: DictConfig, stages: Sequence[str]) -> list[BatchEstimate]:
    """Fail, before any stage runs, if a training batch of ``stages`` cannot fit in memory.

    Args:
        cfg: The composed config.
        stages: The stages that will run (``train_cae``, ``train_bc`` and ``dagger`` train).

    Returns:
        The estimates checked (none if no stage trains or the memory is unknown).

    Raises:
        BatchMemoryError: If the trainer names a GPU and there is none; if a batch's
            estimate exceeds the available memory, naming the key, the estimate, the memory
            and the largest batch that fits. A batch above
            :data:`WARN_FRACTION` of it is logged as a warning.
    """
    estimates = training_batches(cfg, stages)
    if not estimates:
        return []
    accelerator = str(cfg.trainer.accelerator)
    if accelerator in ("gpu", "cuda") and not torch.cuda.is_available():
        raise BatchMemoryError(
            estimates[0].stage,
            f"trainer.accelerator={accelerator}, but torch {torch.__version__} finds no CUDA "
            "device: add trainer=cpu (experiment=paper selects trainer=gpu)",
        )
    free, where = available_memory(accelerator)
    if free is None:
        return []
    for estimate in estimates:
        needs = (
            f"{estimate.key}={estimate.batch_size}: one training batch of {estimate.stage} "
            f"needs about {estimate.bytes / 2**30:.2f} GiB of activations "
            f"({estimate.sample_bytes / 2**20:.2f} MiB a sample, estimated), "
        )
        fits = max(0, math.floor(free / estimate.sample_bytes))
        if estimate.bytes > free:
            raise BatchMemoryError(
                estimate.stage,
                f"{needs}more than the {free / 2**30:.2f} GiB of {where} available: "
                f"lower {estimate.key} (at most ~{fits} fit)",
            )
        if estimate.bytes > WARN_FRACTION * free:
            log.warning(
                "%sover %d%% of the %.2f GiB of %s available (at most ~%d fit)",
                needs,
                100 * WARN_FRACTION,
                free / 2**30,
                where,
                fits,
            )
    return estimates
