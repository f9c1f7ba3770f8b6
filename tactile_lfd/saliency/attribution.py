"""Attribution of the BC network's output to its inputs, and the paper's modality weights.

What is attributed. The BC network's forward inputs, whatever the policy computes them
from: the latent maps of both sensors ``latents`` ``(1, 2, C, L, L)``, the SSIM differences
``ssim`` ``(1, 2)`` and the measured poses ``proprio`` ``(1, 12)``, as
:class:`~tactile_lfd.models.policy.Policy` passes them to
:class:`~tactile_lfd.models.bc_net.BCNet` (captured by a forward hook, so a change of what
the policy feeds or predicts does not touch this module), and its output, the
``(1, K)`` normalised action (``K = 12``). Touch is ``latents`` and ``ssim``; proprioception
is ``proprio``.

Units. Each input is taken in the network's normalised units ``z = (x - mean) / std`` (the
training statistics of :class:`~tactile_lfd.models.normalizer.Normalizer`), the output in
normalised action units. Raw units would make the groups incomparable (metres and radians
against latent activations and SSIM); in normalised units every feature moved by one
training standard deviation, and every output dimension counts alike.

Method (``saliency.attribution``):

- ``grad_x_input`` (default): ``a_k(z_i) = z_i * dy_k/dz_i``. For a linear network this is
  exactly feature ``i``'s contribution to ``y_k - y_k(z = 0)``, the change of the output
  from the prediction at the training mean of every input; for a non-linear one, its first
  order estimate. It weighs how much a feature moves the output *now*, not only how
  sensitive the output is to it: a feature at its training mean gets no weight, one far
  from it (a press the demonstrations rarely saw) much.
- ``gradient``: ``a_k(z_i) = dy_k/dz_i``, the classic saliency map (sensitivity).

The importance of a feature sums ``|a_k|`` over the output dimensions (absolute values per
output, so that opposite effects on two outputs do not cancel). For a network that predicts
a chunk of future commands, the outputs are the 12 of the chunk's first frame, the command
this step's prediction contributes first (:func:`executed_outputs`): attributing the whole
chunk (40 x 12 outputs) would weigh commands 0.67 s ahead like the next one and cost 40
times as much. ``I`` sums it over the
tactile features, ``J`` over the proprioceptive ones (the paper's definitions).

Normalisation ``N`` (``saliency.normalization``), then ``W_i = N(I) / (N(I) + N(J))``,
``W_j = 1 - W_i``:

- ``none`` (default): ``N`` is the identity, so ``W_i`` is touch's share of the summed
  absolute attribution. With ``grad_x_input`` in normalised units both sums are in the same
  units (normalised action), so they are comparable as they stand, and the weights compare
  across steps, stages, episodes and runs.
- ``size``: ``I`` and ``J`` divided by their numbers of features (``2 C L L + 2`` against
  12): the mean importance of one feature of each group, for ``gradient``, where a large
  group's summed sensitivity grows with its size.
- ``minmax``: each of ``I`` and ``J`` rescaled to ``[0, 1]`` over the episode (the curves'
  shapes, as in the paper's figure, but every episode's extremes become 0 and 1, so weights
  do not compare across episodes).

Where ``N(I) + N(J) = 0`` both weights are 0.5.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager

import numpy as np
import torch
from torch import nn

from tactile_lfd.models.bc_net import BCNet
from tactile_lfd.models.normalizer import Normalizer
from tactile_lfd.saliency.schema import AttributionMethod, Normalization

TACTILE_INPUTS = ("latents", "ssim")
"""The BC network's forward inputs that carry touch."""
PROPRIO_INPUTS = ("proprio",)
"""The BC network's forward inputs that carry proprioception."""


def bc_normalizers(net: BCNet) -> dict[str, Normalizer]:
    """The normalisers of ``net``'s forward inputs, by input name."""
    return {"latents": net.latent_norm, "ssim": net.ssim_norm, "proprio": net.proprio_norm}


def executed_outputs(net: BCNet) -> Callable[..., torch.Tensor]:
    """``net``'s forward restricted to its first predicted frame: ``(B, ...) -> (B, 12)``."""

    def forward(**inputs: torch.Tensor) -> torch.Tensor:
        return net.chunked(net(**inputs))[:, 0]

    return forward


def attribute(
    forward: Callable[..., torch.Tensor],
    inputs: Mapping[str, torch.Tensor],
    normalizers: Mapping[str, Normalizer],
    method: AttributionMethod | str = AttributionMethod.grad_x_input,
) -> dict[str, torch.Tensor]:
    """Summed absolute attribution of every output dimension to every input feature.

    One forward and one backward pass on a batch of ``K`` copies of the inputs (copy ``k``
    back-propagates output ``k``); ``forward`` must treat batch items independently (the BC
    networks in evaluation mode do).

    Args:
        forward: The network: keyword inputs ``(1, ...)`` -> outputs ``(1, K)``.
        inputs: Raw inputs by name, batch 1, e.g. ``latents`` ``(1, 2, C, L, L)``,
            ``ssim`` ``(1, 2)``, ``proprio`` ``(1, 12)``.
        normalizers: Each input's normaliser (the module docstring's units); an input
            without one is taken in its raw units.
        method: ``grad_x_input`` or ``gradient`` (module docstring).

    Returns:
        ``{name: (...)}``: ``sum_k |a_k|`` per feature, each the shape of its input without
        the batch dimension; zeros for an input the output does not depend on (or empty).
    """
    method = AttributionMethod(method)
    with torch.no_grad():
        outputs = forward(**inputs).shape[-1]
    normalized, leaves = {}, {}
    for name, x in inputs.items():
        norm = normalizers.get(name) if x.numel() else None
        z = x if norm is None else norm(x)
        leaves[name] = z.detach().repeat(outputs, *[1] * (z.dim() - 1)).requires_grad_()
        normalized[name] = leaves[name] if norm is None else norm.inverse(leaves[name])
    with torch.enable_grad():
        y = forward(**normalized)
        grads = torch.autograd.grad(y.diagonal().sum(), list(leaves.values()), allow_unused=True)
    importance = {}
    for (name, z), grad in zip(leaves.items(), grads, strict=True):
        if grad is None:
            grad = torch.zeros_like(z)
        a = grad * z if method is AttributionMethod.grad_x_input else grad
        importance[name] = a.detach().abs().sum(0)
    return importance


def group_sums(importance: Mapping[str, torch.Tensor]) -> dict[str, float]:
    """Per-step sums: ``tactile`` (``I``), ``proprio`` (``J``) and each tactile input's part.

    Args:
        importance: :func:`attribute`'s result; ``latents`` ``(2, C, L, L)`` splits into the
            ``latents_left`` and ``latents_right`` parts.

    Returns:
        ``tactile``, ``proprio``, ``latents_left``, ``latents_right``, ``ssim`` (floats).
    """
    latents = importance["latents"]
    sides = latents.reshape(2, -1).sum(1) if latents.numel() else torch.zeros(2)
    return {
        "tactile": float(sum(importance[name].sum() for name in TACTILE_INPUTS)),
        "proprio": float(sum(importance[name].sum() for name in PROPRIO_INPUTS)),
        "latents_left": float(sides[0]),
        "latents_right": float(sides[1]),
        "ssim": float(importance["ssim"].sum()),
    }


def group_sizes(importance: Mapping[str, torch.Tensor]) -> tuple[int, int]:
    """The numbers of tactile and proprioceptive features (``size`` normalisation)."""
    return (sum(importance[name].numel() for name in TACTILE_INPUTS),
            sum(importance[name].numel() for name in PROPRIO_INPUTS))


def _minmax(x: np.ndarray) -> np.ndarray:
    """``x`` rescaled to ``[0, 1]`` (zeros where it is constant)."""
    span = np.ptp(x) if x.size else 0.0
    return (x - x.min()) / span if span > 0 else np.zeros_like(x)


def modality_weights(
    tactile: np.ndarray,
    proprio: np.ndarray,
    normalization: Normalization | str = Normalization.none,
    sizes: tuple[int, int] = (1, 1),
) -> tuple[np.ndarray, np.ndarray]:
    """The paper's weights ``W_i = N(I) / (N(I) + N(J))`` and ``W_j = N(J) / (N(I) + N(J))``.

    Args:
        tactile: ``(T,)`` ``I`` of every step of an episode.
        proprio: ``(T,)`` ``J``.
        normalization: ``N`` (module docstring).
        sizes: The groups' numbers of features (:func:`group_sizes`), for ``size``.

    Returns:
        ``W_i`` and ``W_j``, ``(T,)`` each, summing to 1 at every step (0.5 each where
        ``N(I) + N(J) = 0``).
    """
    normalization = Normalization(normalization)
    i, j = np.asarray(tactile, dtype=float), np.asarray(proprio, dtype=float)
    if normalization is Normalization.size:
        i, j = i / max(sizes[0], 1), j / max(sizes[1], 1)
    elif normalization is Normalization.minmax:
        i, j = _minmax(i), _minmax(j)
    total = i + j
    w_i = np.divide(i, total, out=np.full_like(total, 0.5), where=total > 0)
    return w_i, 1.0 - w_i


@contextmanager
def captured_inputs(net: nn.Module) -> Iterator[dict[str, torch.Tensor]]:
    """Capture the inputs of ``net``'s forward calls while the context is open.

    Yields:
        A dict filled, at every call, with the call's arguments by parameter name
        (``latents``, ``ssim``, ``proprio`` for a BC network): the last call's.
    """
    captured: dict[str, torch.Tensor] = {}
    signature = inspect.signature(net.forward)

    def hook(module: nn.Module, args: tuple, kwargs: dict) -> None:
        captured.clear()
        captured.update(signature.bind(*args, **kwargs).arguments)

    handle = net.register_forward_pre_hook(hook, with_kwargs=True)
    try:
        yield captured
    finally:
        handle.remove()
