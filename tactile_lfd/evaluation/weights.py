"""The learned policy as picklable weights, and the policy rebuilt from them in a worker.

Workers never receive a live torch module: :func:`portable_weights` turns what
:func:`~tactile_lfd.evaluation.evaluate` gets into one of

- a state dict of :class:`~tactile_lfd.models.policy.Policy` (``Mapping[str, Tensor]``);
- the path of a file :func:`save_policy` wrote (that state dict, ``torch.save``);
- :class:`StageCheckpoints`: the ``train_cae`` and ``train_bc`` checkpoints of a run
  (``results.json``'s ``cae.checkpoint`` and ``bc.checkpoint``).

:func:`build_policy` rebuilds the policy from ``cfg`` (encoder, fusion, head, tactile stream)
and loads them.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import torch
from hydra.utils import instantiate
from omegaconf import DictConfig

from tactile_lfd.models.policy import Policy
from tactile_lfd.models.training import assemble_policy, build_bc_net, load_encoder, load_policy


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
    """
    if isinstance(weights, StageCheckpoints):
        return load_policy(cfg, load_encoder(cfg, weights.encoder), weights.bc).eval()
    if isinstance(weights, str | Path):
        weights = torch.load(weights, map_location="cpu", weights_only=True)
    policy = fresh_policy(cfg)
    policy.load_state_dict(weights)
    return policy.eval()
