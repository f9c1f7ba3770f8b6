"""Building and loading the policy for inference: networks from config, weights from files.

The one place that turns config and weights into networks outside training
(:mod:`tactile_lfd.models.training` keeps Lightning's fitting):

- :func:`build_bc_net`, :func:`assemble_policy`, :func:`fresh_policy`: networks of ``cfg``;
- :func:`load_encoder`, :func:`load_policy`: from the ``train_cae``/``train_bc`` checkpoints;
- the policy as picklable weights, for worker processes that never receive a live torch
  module (:func:`portable_weights`): a state dict of
  :class:`~tactile_lfd.models.policy.Policy` (``Mapping[str, Tensor]``), the path of a file
  :func:`save_policy` wrote (that state dict, ``torch.save``), or :class:`StageCheckpoints`
  (a run's ``cae.checkpoint`` and ``bc.checkpoint``); :func:`build_policy` rebuilds the
  policy from ``cfg`` and loads them.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import torch
from hydra.utils import instantiate
from omegaconf import DictConfig

from tactile_lfd.models.bc_net import BCNet
from tactile_lfd.models.cae import ConvAutoencoder
from tactile_lfd.models.checkpoints import load_checkpoint
from tactile_lfd.models.modules import BCModule, CAEModule, StageModule
from tactile_lfd.models.policy import Policy


def build_bc_net(cfg: DictConfig, latent_shape: Sequence[int]) -> BCNet:
    """The BC network of ``cfg.fusion`` and ``cfg.policy.head`` (normalisers unfitted)."""
    return BCNet(
        instantiate(cfg.fusion.module),
        instantiate(cfg.policy.head, _partial_=True),
        latent_shape,
        str(cfg.policy.target),
        cfg.policy.step_fraction,
        cfg.policy.chunk,
    )


def _load_weights(module: StageModule, checkpoint: str | Path) -> None:
    module.load_state_dict(load_checkpoint(checkpoint)["state_dict"])


def load_encoder(cfg: DictConfig, checkpoint: str | Path) -> ConvAutoencoder:
    """The encoder of ``cfg.encoder.net`` with the weights of a ``train_cae`` checkpoint.

    Raises:
        CheckpointError: If the checkpoint would run code or is damaged
            (:func:`~tactile_lfd.models.checkpoints.load_checkpoint`).
    """
    module = CAEModule(instantiate(cfg.encoder.net), instantiate(cfg.encoder.optimizer))
    _load_weights(module, checkpoint)
    return module.net.eval()


def load_policy(cfg: DictConfig, encoder: ConvAutoencoder, checkpoint: str | Path) -> Policy:
    """The :class:`Policy` of ``cfg`` with the weights (and normalisers) of a BC checkpoint.

    Raises:
        CheckpointError: As :func:`load_encoder`.
    """
    module = BCModule(
        build_bc_net(cfg, encoder.latent_shape),
        instantiate(cfg.policy.optimizer),
        cfg.policy.lambda_rel,
    )
    _load_weights(module, checkpoint)
    return assemble_policy(cfg, encoder, module.net)


def assemble_policy(cfg: DictConfig, encoder: ConvAutoencoder, net: BCNet) -> Policy:
    """The :class:`Policy` of ``encoder``, ``net`` and ``cfg.policy``'s stream and ensemble."""
    return Policy(encoder, net, instantiate(cfg.policy.tactile), cfg.policy.ensemble_decay)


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
    if isinstance(policy_or_ckpt, torch.nn.Module):
        return {key: value.detach().cpu() for key, value in policy_or_ckpt.state_dict().items()}
    return policy_or_ckpt


def fresh_policy(cfg: DictConfig) -> Policy:
    """An untrained :class:`Policy` of ``cfg.encoder``, ``fusion``, ``policy`` (identity norms)."""
    encoder = instantiate(cfg.encoder.net)
    net = build_bc_net(cfg, encoder.latent_shape)
    return assemble_policy(cfg, encoder.eval(), net)


def save_policy(policy: Policy, path: str | Path) -> Path:
    """Write ``policy``'s state dict to ``path`` (a file :func:`build_policy` reads)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    torch.save(portable_weights(policy), path)
    return path


def build_policy(cfg: DictConfig, weights: PolicyWeights) -> Policy:
    """The :class:`Policy` of ``cfg`` with ``weights``, in evaluation mode.

    Raises:
        RuntimeError: If the weights do not fit the configured networks (torch's message
            names the keys).
        CheckpointError: If a file of ``weights`` would run code or is damaged.
    """
    if isinstance(weights, StageCheckpoints):
        return load_policy(cfg, load_encoder(cfg, weights.encoder), weights.bc).eval()
    if isinstance(weights, str | Path):
        weights = load_checkpoint(weights)
    policy = fresh_policy(cfg)
    policy.load_state_dict(weights)
    return policy.eval()
