"""The BC loss of the paper's equation (3): action error plus relative-position error.

Units. The action term compares normalised actions (each of the 12 dimensions standardised
with training-set statistics), so positions in metres and rotation vectors in radians weigh
alike. The relative position ``d = p_right - p_left`` is computed in metric units from the
de-normalised actions (a difference of normalised positions is not a relative position),
then divided per axis by its training-set standard deviation, so both terms are
dimensionless and of comparable size, and ``lambda_rel = 1`` means "as important as one
standard deviation of the action".

Targets. ``target`` is what the network predicts (:meth:`~tactile_lfd.models.bc_net.BCNet.targets`):
the commanded poses, or their displacement from the measured poses. The relative position
of a displacement is the displacement of ``d``, and the measured part is the same in ``d``
and ``d_hat``, so the term is the paper's ``||d - d_hat||^2`` either way, scaled by the
spread of the target's own ``d``.
"""

from __future__ import annotations

from typing import NamedTuple

import torch

from tactile_lfd.models.normalizer import Normalizer

LEFT_POSITION = slice(0, 3)
RIGHT_POSITION = slice(6, 9)


def relative_position(action: torch.Tensor) -> torch.Tensor:
    """``p_right - p_left`` ``(..., 3)`` of actions ``(..., 12)`` laid out as the proprio."""
    return action[..., RIGHT_POSITION] - action[..., LEFT_POSITION]


class BCLoss(NamedTuple):
    """The total loss and its two terms (batch means of squared norms)."""

    total: torch.Tensor
    action: torch.Tensor
    relative: torch.Tensor


def bc_loss(
    predicted: torch.Tensor,
    target: torch.Tensor,
    action_norm: Normalizer,
    relative_norm: Normalizer,
    lambda_rel: float,
) -> BCLoss:
    """``||a - a_hat||^2 + lambda_rel ||(d - d_hat) / std_d||^2``, averaged.

    The mean runs over the batch and the frames of a chunk.

    Args:
        predicted: Normalised predicted actions ``(B, K, 12)`` (K frames of a chunk).
        target: Metric targets ``(B, K, 12)``: commanded poses, or their displacement from
            the measured ones (module docstring).
        action_norm: The actions' normaliser.
        relative_norm: The normaliser of ``d`` (only its ``std`` matters: means cancel).
        lambda_rel: Weight of the relative-position term.
    """
    action_term = (predicted - action_norm(target)).square().sum(-1).mean()
    d_error = relative_norm(relative_position(target)) - relative_norm(
        relative_position(action_norm.inverse(predicted))
    )
    relative_term = d_error.square().sum(-1).mean()
    return BCLoss(action_term + lambda_rel * relative_term, action_term, relative_term)
