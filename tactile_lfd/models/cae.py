"""The convolutional autoencoder (CAE) of the paper's section III-C."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import torch
from hydra.utils import instantiate
from torch import nn

from tactile_lfd.models.checkpoints import (
    checked_config,
    load_checkpoint,
    load_weights,
    net_weights,
)
from tactile_lfd.models.layers import conv_stack, halvings


def binary_input(images: torch.Tensor) -> torch.Tensor:
    """Binary images (``{0, 1}`` or ``{0, 255}``, any dtype) as the CAE's float ``{0, 1}`` input."""
    return (images > 0).float()


class ConvAutoencoder(nn.Module):
    """Binary tactile image ``(B, 1, S, S)`` -> latent maps ``(B, C, L, L)`` -> logits.

    The encoder has one conv layer per entry of ``channels``; the decoder mirrors it back to
    one channel, so the paper's ``channels`` of length 4 give its eight conv layers. The
    number of stride-2 stages, ``log2(S / L)``, follows from the input size: the encoder
    halves the size in its first layers, the decoder doubles it in its last ones, so every
    input size ``16 * 2**k`` (with ``k <= len(channels)``) gives ``L x L`` latents.

    Args:
        input_size: Side ``S`` of the square input images.
        channels: Output channels of the encoder's conv layers; the last is ``C``.
        latent_size: Side ``L`` of the latent maps.
    """

    def __init__(self, input_size: int, channels: Sequence[int], latent_size: int = 16) -> None:
        super().__init__()
        stages = halvings(input_size, latent_size)
        channels = list(channels)
        self.input_size = input_size
        self.latent_shape = (channels[-1], latent_size, latent_size)
        self.encoder = conv_stack(1, channels, stages)
        self.decoder = conv_stack(channels[-1], [*channels[-2::-1], 1], stages, upsample=True)

    @classmethod
    def from_checkpoint(cls, path: str | Path) -> ConvAutoencoder:
        """The trained encoder of a ``train_cae`` checkpoint, without a composed config.

        The checkpoint holds its ``encoder.net`` section (``config``), so it describes
        itself; read with :func:`~tactile_lfd.models.checkpoints.load_checkpoint`.

        Args:
            path: A ``train_cae`` checkpoint (``cae/checkpoints/*.ckpt``).

        Returns:
            The encoder, in evaluation mode.

        Raises:
            CheckpointError: If the file would run code, is damaged, holds no config or
                names a class that is not a :class:`ConvAutoencoder`.
        """
        contents = load_checkpoint(path)
        config = checked_config(contents, path, (ConvAutoencoder,))
        net = instantiate(config.encoder.net)
        load_weights(net, net_weights(contents, path), path)
        return net.eval()

    def encode(self, images: torch.Tensor) -> torch.Tensor:
        """Latent maps of ``images`` ``(B, 1, S, S)`` in ``[0, 1]``: ``(B, C, L, L)``."""
        return self.encoder(images)

    def decode(self, latents: torch.Tensor) -> torch.Tensor:
        """Reconstruction logits ``(B, 1, S, S)`` of ``latents`` ``(B, C, L, L)``."""
        return self.decoder(latents)

    def forward(self, images: torch.Tensor) -> torch.Tensor:
        """Reconstruction logits ``(B, 1, S, S)``; ``sigmoid`` of them is the image."""
        return self.decode(self.encode(images))
