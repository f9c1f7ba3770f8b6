"""The closed-loop policy: encoder + tactile stream + BC network (fusion, head, normalisers)."""

from __future__ import annotations

from collections import deque

import numpy as np
import torch
from torch import nn

from tactile_lfd.models.bc_net import BCNet
from tactile_lfd.models.cae import binary_input
from tactile_lfd.models.tactile_stream import LiveTactile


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
        encoder: Module with ``encode(images (B, 1, S, S)) -> (B, C, L, L)``.
        net: The trained BC network.
        tactile: The tactile stream the network was trained with.
        ensemble_decay: The ensemble's weight exponent per step of age.
    """

    def __init__(
        self, encoder: nn.Module, net: BCNet, tactile: LiveTactile, ensemble_decay: float = 0.0
    ) -> None:
        super().__init__()
        self.encoder, self.net, self.tactile = encoder, net, tactile
        self.ensemble_decay = float(ensemble_decay)
        self._chunks: deque[np.ndarray] = deque(maxlen=net.chunk)
        self.eval()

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
            latents = self.encoder.encode(binary_input(images[:, None]))[None]
            latents, ssim_t = self.tactile.step(latents, ssim_t)
        chunk = self.net.decode(self.net(latents, ssim_t, proprio_t), proprio_t)[0]
        return self._ensembled(chunk.cpu().numpy())
