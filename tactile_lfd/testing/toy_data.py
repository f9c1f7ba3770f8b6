"""Toy processed episodes for the models' tests and benchmarks (no simulation needed).

Each frame shows a hexagonal-ish grid of pins (discs) pushed radially away from a contact
point by a press that rises and falls over the episode; proprio follows a smooth path and
the action is the next pose plus a press-dependent squeeze, so touch carries information
about the action.
"""

from __future__ import annotations

import numpy as np
import torch
import torch.nn.functional as F  # noqa: N812
from hydra.utils import instantiate
from omegaconf import DictConfig

from tactile_lfd.data.processed import ProcessedEpisode
from tactile_lfd.models.bc_net import build_bc_net
from tactile_lfd.models.datamodules import DemoDataModule
from tactile_lfd.models.latents import encode_episodes
from tactile_lfd.models.policy import Policy
from tactile_lfd.models.schema import SplitConfig


def pin_images(press: np.ndarray, centre: np.ndarray, size: int) -> np.ndarray:
    """Binary pin images ``(T, S, S)`` uint8 in ``{0, 1}`` for presses ``(T,)`` in ``[0, 1]``.

    Pins are squares about a quarter of their spacing (``S / 12``) wide.

    Args:
        press: Press depth per frame; pins move up to half their spacing.
        centre: ``(2,)`` contact point in ``[0, 1]`` image coordinates.
        size: Image side ``S``.
    """
    pitch = max(4, size // 12)
    ys, xs = np.meshgrid(
        np.arange(pitch / 2, size, pitch), np.arange(pitch / 2, size, pitch), indexing="ij"
    )
    xs = xs + (np.arange(len(xs))[:, None] % 2) * pitch / 2
    pins = np.stack([ys.ravel(), xs.ravel()], -1)
    offset = pins - centre * size
    distance = np.linalg.norm(offset, axis=-1, keepdims=True) + 1e-6
    push = np.exp(-((distance / (0.25 * size)) ** 2)) * offset / distance * pitch / 2
    moved = np.rint(pins[None] + press[:, None, None] * push[None]).astype(int)
    moved = moved.clip(0, size - 1)
    images = np.zeros((len(press), size, size), np.float32)
    frames = np.repeat(np.arange(len(press)), len(pins))
    images[frames, moved[..., 0].ravel(), moved[..., 1].ravel()] = 1
    radius = max(1, pitch // 4)
    dilated = F.max_pool2d(torch.from_numpy(images)[:, None], 2 * radius + 1, 1, radius)
    return dilated[:, 0].numpy().astype(np.uint8)


def toy_episode(name: str, kind: str, frames: int, size: int, seed: int) -> ProcessedEpisode:
    """One toy episode of ``frames`` frames of ``size`` px."""
    rng = np.random.default_rng(seed)
    phase = np.linspace(0, 1, frames, dtype=np.float32)
    press = np.sin(np.pi * phase) ** 2 * rng.uniform(0.5, 1.0, 2)[:, None]  # (2, T)
    tactile = np.stack([pin_images(p, rng.uniform(0.3, 0.7, 2), size) for p in press], 1)
    ssim = (1 - 0.3 * press.T).astype(np.float32)
    start, goal = rng.normal(0, 0.02, (2, 12)).astype(np.float32)
    proprio = start + phase[:, None] * (goal - start)
    squeeze = np.zeros((frames, 12), np.float32)
    squeeze[:, 0], squeeze[:, 6] = 0.01 * press[0], -0.01 * press[1]
    action = np.roll(proprio, -1, axis=0) + squeeze
    return ProcessedEpisode(
        name=name,
        kind=kind,
        time=phase.astype(np.float64) * frames / 60,
        tactile=tactile,
        ssim=ssim,
        proprio=proprio,
        action=action,
    )


def toy_episodes(
    demos: int = 5, cae_trials: int = 3, frames: int = 16, size: int = 64, seed: int = 0
) -> list[ProcessedEpisode]:
    """``demos`` demonstrations (``demo_i``) and ``cae_trials`` random trials (``trial_i``)."""
    return [toy_episode(f"demo_{i}", "demo", frames, size, seed + i) for i in range(demos)] + [
        toy_episode(f"trial_{i}", "cae_trial", frames, size, seed + 1000 + i)
        for i in range(cae_trials)
    ]


def toy_policy(cfg: DictConfig, demos: list[ProcessedEpisode]) -> tuple[Policy, DemoDataModule]:
    """An untrained policy of ``cfg`` whose normalisers are fitted on ``demos``.

    The encoder and BC network are initialised from ``torch.manual_seed(0)``; ``cfg`` should
    use a small encoder (``encoder=cae_small``: 16x16x16 latents). Returns the policy and
    the data module of its split (30 % validation).
    """
    torch.manual_seed(0)
    encoder, net = instantiate(cfg.encoder.net), build_bc_net(cfg, (16, 16, 16))
    tactile = instantiate(cfg.policy.tactile)
    latents = encode_episodes(encoder, demos) if net.uses_tactile else None
    data = DemoDataModule(demos, latents, tactile, split=SplitConfig(0.3, 0.0, 0), batch_size=4,
                          chunk=cfg.policy.chunk)
    net.fit_normalizers(data.train_arrays())
    return Policy(encoder, net, tactile, cfg.policy.ensemble_decay,
                  replan_every=cfg.policy.replan_every), data
