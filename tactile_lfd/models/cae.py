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
from tactile_lfd.models.inference import FrozenGraph
from tactile_lfd.models.layers import conv_stack, halvings


def unit_input(images: torch.Tensor) -> torch.Tensor:
    """Tactile images as the CAE's float input in ``[0, 1]``.

    Args:
        images: Binary images of an integer dtype (``{0, 1}`` or ``{0, 255}``: foreground
            where positive), or grey levels in ``[0, 1]`` of a floating dtype (what
            ``preprocess.threshold=null`` stores), any shape.
    """
    if images.is_floating_point():
        return images.float()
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


class _UnitEncode(nn.Module):
    """``encoder.encode(unit_input(images))`` as one module, to be traced."""

    def __init__(self, encoder: nn.Module) -> None:
        super().__init__()
        self.encoder = encoder

    def forward(self, images: torch.Tensor) -> torch.Tensor:
        """``images`` ``(B, 1, S, S)`` (as :func:`unit_input` takes them) -> ``(B, C, L, L)``."""
        return self.encoder.encode(unit_input(images))


class InferenceEncoder(FrozenGraph):
    """The encoder half of a CAE for inference only: tactile images -> latent maps.

    A :class:`~tactile_lfd.models.inference.FrozenGraph` of ``unit_input`` and the
    encoder's conv layers, optimised for inference (``torch.jit.optimize_for_inference``:
    oneDNN convolutions on pre-packed weights, in-place ReLUs, one layout conversion in and
    one out). The decoder is never run. Its output equals
    ``encoder.encode(unit_input(images))`` bit for bit on this project's CPUs
    (``tests/test_models_inference.py`` checks it to 1e-6; ``benchmarks/bench_policy.py``
    reports whether they are identical), in 1.1-1.15x less time at 256 px
    (docs/BENCHMARKS.md). The graph is rebuilt when the encoder's weights or the images'
    dtype change (the trace keeps :func:`unit_input`'s branch for it); on CUDA, with
    ``frozen=False`` or in training mode it runs ``encoder.encode`` under
    ``torch.inference_mode`` instead (the plain path).

    Args:
        encoder: Module with ``encode(images (B, 1, S, S) in [0, 1]) -> (B, C, L, L)``
            whose ``encode`` can be traced (the conv stack of :class:`ConvAutoencoder`).
        frozen: Use the frozen graph on the CPU (``False``: always the plain path).

    Call it with binary ``images`` ``(B, 1, S, S)`` of an integer dtype, or grey levels in
    ``[0, 1]``; it returns latents ``(B, C, L, L)`` as inference tensors.
    """

    def __init__(self, encoder: nn.Module, frozen: bool = True) -> None:
        super().__init__(_UnitEncode(encoder).eval(), optimize=True, frozen=frozen)
        self.encoder = encoder
