"""The closed-loop policy: encoder + tactile stream + BC network (fusion, head, normalisers)."""

from __future__ import annotations

from collections import deque
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import torch
from hydra.utils import instantiate
from omegaconf import DictConfig
from torch import nn

from tactile_lfd.models.bc_net import BCNet, build_bc_net
from tactile_lfd.models.cae import ConvAutoencoder, InferenceEncoder
from tactile_lfd.models.checkpoints import (
    CheckpointError,
    checked_config,
    load_checkpoint,
    load_weights,
    plain_config,
)
from tactile_lfd.models.tactile_stream import LiveTactile

POLICY_FORMAT = "tactile_lfd.policy/1"
"""The mark of a file :meth:`Policy.save` wrote (``{"format", "config", "state_dict"}``)."""

CONFIG_SECTIONS = {
    "encoder": ("net",),
    "fusion": ("module",),
    "policy": ("head", "tactile", "target", "step_fraction", "chunk", "ensemble_decay"),
    "preprocess": None,
}
"""What a saved policy holds of the config: per group its keys (``None``: all of it).

The networks are built from ``encoder``, ``fusion`` and ``policy``; ``preprocess`` is how
raw TacTip frames become the binary images and SSIM that :meth:`Policy.act` takes (held for
the user who runs the policy on raw frames, e.g.
``TactileFeatures.from_config(policy.config["preprocess"])``).
"""


def policy_config(cfg: DictConfig) -> dict[str, Any]:
    """The sections of :data:`CONFIG_SECTIONS` of ``cfg``, resolved, as plain containers."""
    out: dict[str, Any] = {}
    for group, keys in CONFIG_SECTIONS.items():
        section = plain_config(cfg[group])
        out[group] = section if keys is None else {key: section[key] for key in keys}
    return out


class Policy(nn.Module):
    """Maps one step's preprocessed observation to the 12-D action.

    Inputs are what preprocessing gives at control time, exactly as in training: binary
    tactile images, the SSIM differences and the measured poses. The tactile stream makes
    the frozen-tactile baseline hold touch at the first step after :meth:`reset`.

    Temporal ensembling (a network predicting chunks of K > 1 frames): the chunks of the
    last K steps each hold a prediction for the current frame; the command is their mean
    weighted by ``exp(ensemble_decay * age)``, age in steps (0 for the chunk just
    predicted): a positive decay trusts the older predictions more, as in ACT, so the
    command changes smoothly; 0 averages them alike.

    Args:
        encoder: Module with ``encode(images (B, 1, S, S)) -> (B, C, L, L)``; :meth:`act`
            runs it through an :class:`~tactile_lfd.models.cae.InferenceEncoder`.
        net: The trained BC network.
        tactile: The tactile stream the network was trained with.
        ensemble_decay: The ensemble's weight exponent per step of age.
        config: The plain config sections that build this policy (:func:`policy_config`),
            saved with its weights by :meth:`save`; ``{}`` if unknown.
    """

    def __init__(
        self,
        encoder: nn.Module,
        net: BCNet,
        tactile: LiveTactile,
        ensemble_decay: float = 0.0,
        config: Mapping[str, Any] | None = None,
    ) -> None:
        super().__init__()
        self.encoder, self.net, self.tactile = encoder, net, tactile
        # what act encodes with: the encoder half only, frozen for inference on the CPU
        self.inference_encoder = InferenceEncoder(encoder)
        self.ensemble_decay = float(ensemble_decay)
        self.config = dict(config or {})
        self._chunks: deque[np.ndarray] = deque(maxlen=net.chunk)
        self.eval()

    @classmethod
    def from_config(
        cls, cfg: DictConfig, encoder: ConvAutoencoder | None = None, net: BCNet | None = None
    ) -> Policy:
        """The policy of ``cfg``'s encoder, fusion and policy sections.

        Args:
            cfg: The composed config, or the sections a saved policy holds.
            encoder: A (trained) encoder; default: a fresh one of ``cfg.encoder.net``.
            net: A (trained) BC network; default: a fresh one (identity normalisers).

        Returns:
            The policy in evaluation mode, its :attr:`config` taken from ``cfg``.
        """
        encoder = instantiate(cfg.encoder.net) if encoder is None else encoder
        net = build_bc_net(cfg, encoder.latent_shape) if net is None else net
        tactile = instantiate(cfg.policy.tactile)
        return cls(encoder.eval(), net, tactile, cfg.policy.ensemble_decay, policy_config(cfg))

    @classmethod
    def from_checkpoint(cls, path: str | Path) -> Policy:
        """The policy :meth:`save` wrote to ``path``, without a composed config.

        A trained run has one at ``bc/policy.pt`` (``results.json``'s ``bc.policy``).

        Args:
            path: A file of :meth:`save`.

        Returns:
            The policy with its weights and normalisers, in evaluation mode.

        Raises:
            CheckpointError: If the file would run code, is damaged, is not a saved policy
                or its config names a class that is not a network of
                :mod:`tactile_lfd.models`.
        """
        contents = read_policy_file(path)
        config = checked_config(contents, path, (nn.Module, LiveTactile))
        policy = cls.from_config(config)
        load_weights(policy, contents["state_dict"], path)
        return policy.eval()

    def save(self, path: str | Path) -> Path:
        """Write the weights (normalisers included) and :attr:`config` to ``path``.

        Returns:
            ``path`` (its folders created): a file :meth:`from_checkpoint` reads, and
            :func:`~tactile_lfd.models.factory.build_policy` with a config.
        """
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        torch.save({"format": POLICY_FORMAT, "config": self.config,
                    "state_dict": self.cpu_state_dict()}, path)
        return path

    def cpu_state_dict(self) -> dict[str, torch.Tensor]:
        """The state dict (weights and normalisers), detached, on the CPU."""
        return {key: value.detach().cpu() for key, value in self.state_dict().items()}

    def reset(self) -> None:
        """Start a new episode."""
        self.tactile.reset()
        self._chunks.clear()

    def _ensembled(self, chunk: np.ndarray) -> np.ndarray:
        """Add this step's ``(K, 12)`` chunk; the ensembled ``(12,)`` command for now."""
        self._chunks.appendleft(chunk)
        ages = np.arange(len(self._chunks))
        predictions = np.stack([c[age] for c, age in zip(self._chunks, ages, strict=True)])
        weights = np.exp(self.ensemble_decay * (ages - ages[-1]))
        return (weights @ predictions / weights.sum()).astype(np.float32)

    @torch.no_grad()
    def act(
        self,
        tactile_left: np.ndarray,
        tactile_right: np.ndarray,
        ssim: np.ndarray,
        proprio: np.ndarray,
    ) -> np.ndarray:
        """The action for one step.

        Args:
            tactile_left: ``(S, S)`` binary image (``{0, 1}`` or ``{0, 255}``), left sensor.
            tactile_right: ``(S, S)`` binary image of the right sensor.
            ssim: ``(2,)`` SSIM of each image against the episode's first frame.
            proprio: ``(12,)`` measured poses ``[p_left, r_left, p_right, r_right]``.

        Returns:
            ``(12,)`` float32 target poses, same layout, metric.
        """
        device = self.net.action_norm.mean.device
        proprio_t = torch.as_tensor(proprio, dtype=torch.float32, device=device)[None]
        ssim_t = torch.as_tensor(ssim, dtype=torch.float32, device=device)[None]
        latents = torch.zeros(1, 0, device=device)
        if self.net.uses_tactile:
            images = torch.as_tensor(np.stack([tactile_left, tactile_right]), device=device)
            latents = self.inference_encoder(images[:, None])[None]
            latents, ssim_t = self.tactile.step(latents, ssim_t)
        chunk = self.net.decode(self.net(latents, ssim_t, proprio_t), proprio_t)[0]
        return self._ensembled(chunk.cpu().numpy())


def read_policy_file(path: str | Path) -> dict[str, Any]:
    """The contents of a file :meth:`Policy.save` wrote, read without running code.

    Raises:
        CheckpointError: If the file would run code, is damaged or is not a saved policy.
    """
    contents = load_checkpoint(path)
    if contents.get("format") != POLICY_FORMAT or "state_dict" not in contents:
        raise CheckpointError(f"{path} is not a saved policy (no format {POLICY_FORMAT!r})")
    return contents
