"""Building and loading the policy for inference: networks from config, weights from files.

The one place that turns a composed config and weights into networks outside training
(:mod:`tactile_lfd.models.training` keeps Lightning's fitting; a policy of its own saved
config is :meth:`~tactile_lfd.models.policy.Policy.from_checkpoint`):

- :func:`load_encoder`, :func:`load_policy`: from the ``train_cae``/``train_bc`` checkpoints;
- the policy as picklable weights, for worker processes that never receive a live torch
  module (:func:`portable_weights`): a state dict of
  :class:`~tactile_lfd.models.policy.Policy` (``Mapping[str, Tensor]``), the path of a file
  :meth:`~tactile_lfd.models.policy.Policy.save` wrote, or :class:`StageCheckpoints`
  (a run's ``cae.checkpoint`` and ``bc.checkpoint``); :func:`build_policy` rebuilds the
  policy from ``cfg`` and loads them.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import torch
from hydra.utils import instantiate
from omegaconf import DictConfig

from tactile_lfd.models.bc_net import build_bc_net
from tactile_lfd.models.cae import ConvAutoencoder
from tactile_lfd.models.checkpoints import load_checkpoint, load_weights, net_weights
from tactile_lfd.models.policy import Policy, read_policy_file


def load_encoder(cfg: DictConfig, checkpoint: str | Path) -> ConvAutoencoder:
    """The encoder of ``cfg.encoder.net`` with the weights of a ``train_cae`` checkpoint.

    Raises:
        CheckpointError: If the checkpoint would run code, is damaged
            (:func:`~tactile_lfd.models.checkpoints.load_checkpoint`), or its weights are not
            finite or do not fit the network (:func:`~.checkpoints.load_weights`).
    """
    net = instantiate(cfg.encoder.net)
    load_weights(net, net_weights(load_checkpoint(checkpoint), checkpoint), checkpoint)
    return net.eval()


def load_policy(cfg: DictConfig, encoder: ConvAutoencoder, checkpoint: str | Path) -> Policy:
    """The :class:`Policy` of ``cfg`` with the weights (and normalisers) of a BC checkpoint.

    Raises:
        CheckpointError: As :func:`load_encoder`.
    """
    net = build_bc_net(cfg, encoder.latent_shape)
    load_weights(net, net_weights(load_checkpoint(checkpoint), checkpoint), checkpoint)
    return Policy.from_config(cfg, encoder, net)


@dataclass(frozen=True)
class StageCheckpoints:
    """A run's encoder and BC checkpoints (paths)."""

    encoder: str
    bc: str


PolicyWeights = Mapping[str, torch.Tensor] | str | Path | StageCheckpoints


def portable_weights(policy_or_ckpt: Policy | PolicyWeights) -> PolicyWeights:
    """``policy_or_ckpt`` as something a worker process can receive (module docstring).

    A :class:`Policy` becomes its state dict on the CPU; anything else is returned as is.
    """
    return policy_or_ckpt.cpu_state_dict() if isinstance(policy_or_ckpt, Policy) else policy_or_ckpt


def build_policy(cfg: DictConfig, weights: PolicyWeights) -> Policy:
    """The :class:`Policy` of ``cfg`` with ``weights``, in evaluation mode.

    Raises:
        RuntimeError: If in-memory weights do not fit the configured networks (torch's
            message names the keys).
        CheckpointError: If a file of ``weights`` would run code, is damaged, is not what
            it should be or its weights do not fit (naming the file).
    """
    if isinstance(weights, StageCheckpoints):
        return load_policy(cfg, load_encoder(cfg, weights.encoder), weights.bc).eval()
    policy = Policy.from_config(cfg)
    if isinstance(weights, str | Path):
        load_weights(policy, read_policy_file(weights)["state_dict"], weights)
    else:
        policy.load_state_dict(weights)
    return policy.eval()
