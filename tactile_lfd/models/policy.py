"""The closed-loop policy: encoder + tactile stream + BC network (fusion, head, normalisers)."""

from __future__ import annotations

import copy
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch
from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf
from torch import nn

from tactile_lfd.models.bc_net import ACTION_DIM, BCNet, build_bc_net
from tactile_lfd.models.cae import ConvAutoencoder, InferenceEncoder
from tactile_lfd.models.checkpoints import (
    CheckpointError,
    checked_config,
    load_checkpoint,
    load_weights,
    plain_config,
)
from tactile_lfd.models.chunk_ensemble import ChunkEnsemble
from tactile_lfd.models.inference import FrozenGraph
from tactile_lfd.models.tactile_stream import LiveTactile
from tactile_lfd.versions import ADDED_POLICY_KEYS

POLICY_FORMAT = "tactile_lfd.policy/1"
"""The mark of a file :meth:`Policy.save` wrote (``{"format", "config", "state_dict"}``)."""

CONFIG_SECTIONS = {
    "encoder": ("net",),
    "fusion": ("module",),
    "policy": ("head", "tactile", "target", "step_fraction", "chunk", "ssim_feature",
               "ensemble_decay", "replan_every"),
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


@dataclass
class EpisodeMemory:
    """What the policy keeps of one episode between its steps (:meth:`Policy.memory`).

    Attributes:
        tactile: The episode's own tactile stream (the frozen one holds its first frame).
        ensemble: The live chunks and the command they give (:class:`ChunkEnsemble`).
        images: ``(2, S, S)`` the last step's binary images; ``None`` before the first.
        latents: ``(2, C, L, L)`` their latent maps.
    """

    tactile: LiveTactile
    ensemble: ChunkEnsemble
    images: np.ndarray | None = None
    latents: torch.Tensor | None = None


class Policy(nn.Module):
    """Maps one step's preprocessed observation to the 12-D action.

    Inputs are what preprocessing gives at control time, exactly as in training: binary
    tactile images, the SSIM differences and the measured poses. The tactile stream makes
    the frozen-tactile baseline hold touch at the first step after :meth:`reset`.

    Temporal ensembling (a network predicting chunks of K > 1 frames): the chunks of the
    last K steps each hold a prediction for the current frame; the command is their mean
    weighted by ``exp(ensemble_decay * age)``, age in steps (0 for the chunk just
    predicted): a positive decay trusts the older predictions more, as in ACT, so the
    command changes smoothly; 0 averages them alike. With ``replan_every`` R > 1 a chunk is
    predicted every R-th step only, executed open loop in between
    (:class:`~tactile_lfd.models.chunk_ensemble.ChunkEnsemble`).

    Several episodes step together through :meth:`act_batch`, each with its own
    :class:`EpisodeMemory`; :meth:`act` is one episode's step with the policy's own memory.
    Either gives every episode the actions it gets alone, bit for bit: an image equal to its
    sensor's image of the step before keeps its latents (the encoder is deterministic;
    :attr:`keep_latents`), the others are encoded two at a time (as one step encodes its two
    images: CPU convolutions may round differently at other batch sizes), and the head runs
    on one step at a time. Both run as frozen graphs on the CPU
    (:class:`~tactile_lfd.models.inference.FrozenGraph`): the head's is the eager head's
    arithmetic without its per-call Python, so its numbers are the same.

    Args:
        encoder: Module with ``encode(images (B, 1, S, S)) -> (B, C, L, L)``; :meth:`act`
            runs it through an :class:`~tactile_lfd.models.cae.InferenceEncoder`.
        net: The trained BC network.
        tactile: The tactile stream the network was trained with.
        ensemble_decay: The ensemble's weight exponent per step of age.
        replan_every: Steps between predicted chunks, in ``[1, K]``.
        config: The plain config sections that build this policy (:func:`policy_config`),
            saved with its weights by :meth:`save`; ``{}`` if unknown.

    Attributes:
        keep_latents: Reuse the latents of an image equal to its sensor's last one (the
            default; ``False`` encodes every image, e.g. to measure what reuse saves).
    """

    def __init__(
        self,
        encoder: nn.Module,
        net: BCNet,
        tactile: LiveTactile,
        ensemble_decay: float = 0.0,
        config: Mapping[str, Any] | None = None,
        replan_every: int = 1,
    ) -> None:
        super().__init__()
        self.encoder, self.net, self.tactile = encoder, net, tactile
        # what act encodes with: the encoder half only, frozen for inference on the CPU
        self.inference_encoder = InferenceEncoder(encoder)
        # and the head with it: one step's fusion, head and decoding, frozen (same numbers)
        self.inference_head = FrozenGraph(_DecodedHead(net).eval())
        self.ensemble_decay = float(ensemble_decay)
        self.replan_every = int(replan_every)
        self.config = dict(config or {})
        self.keep_latents = True
        self._memory = self.memory()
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
        return cls(encoder.eval(), net, tactile, cfg.policy.ensemble_decay, policy_config(cfg),
                   cfg.policy.replan_every)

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
        # a file saved before a policy key existed: the value every such policy had
        config = OmegaConf.merge({"policy": ADDED_POLICY_KEYS}, config)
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

    def memory(self) -> EpisodeMemory:
        """A new episode's memory, for :meth:`act_batch`."""
        tactile = copy.deepcopy(self.tactile)
        tactile.reset()
        ensemble = ChunkEnsemble(self.net.chunk, self.ensemble_decay, self.replan_every)
        return EpisodeMemory(tactile, ensemble)

    def reset(self) -> None:
        """Start a new episode (of :meth:`act`)."""
        self._memory = self.memory()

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
        images = np.stack([tactile_left, tactile_right])[None]
        return self.act_batch(images, ssim[None], proprio[None], [self._memory])[0]

    @torch.no_grad()
    def act_batch(
        self,
        images: np.ndarray,
        ssim: np.ndarray,
        proprio: np.ndarray,
        memories: Sequence[EpisodeMemory],
    ) -> np.ndarray:
        """One step of ``B`` episodes at once, each as :meth:`act` would take it alone.

        Args:
            images: ``(B, 2, S, S)`` binary images (left, right) of each episode's step.
            ssim: ``(B, 2)`` their SSIM against their episode's first frames.
            proprio: ``(B, 12)`` measured poses.
            memories: Each episode's :class:`EpisodeMemory` (:meth:`memory` at its start).

        Returns:
            ``(B, 12)`` float32 target poses.
        """
        due = [b for b, memory in enumerate(memories) if memory.ensemble.due]
        chunks: list[np.ndarray | None] = [None] * len(memories)
        if due:
            predicted = self.chunk_batch(images[due], ssim[due], proprio[due],
                                         [memories[b] for b in due])
            for b, chunk in zip(due, predicted, strict=True):
                chunks[b] = chunk
        return np.stack([memory.ensemble.command(chunk)
                         for memory, chunk in zip(memories, chunks, strict=True)])

    @torch.no_grad()
    def chunk_batch(self, images: np.ndarray, ssim: np.ndarray, proprio: np.ndarray,
                    memories: Sequence[EpisodeMemory]) -> np.ndarray:
        """This step's predicted chunks of ``B`` episodes, before temporal ensembling.

        The arguments are :meth:`act_batch`'s. Updates each memory's tactile state and
        latents, not its chunks (:meth:`act_batch` ensembles them; a caller that blends
        several policies' chunks does it itself).

        Returns:
            ``(B, K, 12)`` float32 commands of the next K frames, metric.
        """
        device = self.net.action_norm.mean.device
        proprio_t = torch.as_tensor(proprio, dtype=torch.float32, device=device)
        ssim_t = torch.as_tensor(ssim, dtype=torch.float32, device=device)
        latents = self._latents(images, memories) if self.net.uses_tactile else None
        chunks = np.empty((len(memories), self.net.chunk, ACTION_DIM), dtype=np.float32)
        for b, memory in enumerate(memories):
            step_ssim, step_proprio = ssim_t[b : b + 1], proprio_t[b : b + 1]
            step_latents = torch.zeros(1, 0, device=device)
            if latents is not None:
                step_latents, step_ssim = memory.tactile.step(latents[b][None], step_ssim)
            chunks[b] = self.inference_head(step_latents, step_ssim, step_proprio)[0].cpu().numpy()
        return chunks

    def _latents(self, images: np.ndarray, memories: Sequence[EpisodeMemory]) -> torch.Tensor:
        """``(B, 2, C, L, L)`` latents of ``images`` ``(B, 2, S, S)``; updates ``memories``.

        An image equal to its sensor's last one keeps its latents; the others are encoded in
        pairs (an odd one beside itself).
        """
        fresh = [
            (b, side)
            for b, memory in enumerate(memories)
            for side in range(2)
            if not self.keep_latents
            or memory.images is None
            or not np.array_equal(images[b, side], memory.images[side])
        ]
        encoded: dict[tuple[int, int], torch.Tensor] = {}
        if fresh:
            device = self.net.action_norm.mean.device
            order = fresh + fresh[-1:] * (len(fresh) % 2)
            stacked = np.stack([images[b, side] for b, side in order])[:, None]
            batch = torch.as_tensor(stacked, device=device)
            pairs = [self.inference_encoder(batch[i : i + 2]) for i in range(0, len(order), 2)]
            encoded = dict(zip(fresh, torch.cat(pairs), strict=False))
        out = []
        for b, memory in enumerate(memories):
            kept = memory.latents
            step = torch.stack(
                [encoded[b, side] if (b, side) in encoded else kept[side] for side in range(2)]
            )
            memory.images, memory.latents = images[b].copy(), step
            out.append(step)
        return torch.stack(out)


class _DecodedHead(nn.Module):
    """``net.decode(net(latents, ssim, proprio), proprio)`` as one module, to be traced."""

    def __init__(self, net: BCNet) -> None:
        super().__init__()
        self.net = net

    def forward(self, latents: torch.Tensor, ssim: torch.Tensor, proprio: torch.Tensor
                ) -> torch.Tensor:
        """:meth:`BCNet.forward`'s inputs -> ``(B, K, 12)`` metric commands."""
        return self.net.decode(self.net(latents, ssim, proprio), proprio)


def read_policy_file(path: str | Path) -> dict[str, Any]:
    """The contents of a file :meth:`Policy.save` wrote, read without running code.

    Raises:
        CheckpointError: If the file would run code, is damaged or is not a saved policy.
    """
    contents = load_checkpoint(path)
    if contents.get("format") != POLICY_FORMAT or "state_dict" not in contents:
        raise CheckpointError(f"{path} is not a saved policy (no format {POLICY_FORMAT!r})")
    return contents
