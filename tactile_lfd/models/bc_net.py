"""The BC network: input normalisers, a fusion and a head (section III-D).

What the head predicts (``target``):

- ``"absolute"`` (default, the paper's): the commanded poses ``a_t``.
- ``"delta"``: the displacement ``a_t - s_t`` of the commanded poses from the measured
  ones (positions and rotation vectors component by component), standardised by its own
  training-set statistics; the command at the env interface is still the absolute pose
  ``s_t + delta`` (:meth:`BCNet.decode`). An absolute target is almost the measured pose,
  so a network can fit it by copying its proprio input (the "copycat" problem); the
  displacement is what differs from step to step. In closed loop, though, a displacement
  policy integrates its errors (a bias is a drift), which 5 demonstrations do not teach it
  to correct. ``step_fraction`` executes only that fraction of the predicted
  displacement per control step: with a target several frames ahead
  (``preprocess.command_lead``), ``step_fraction = control period / lead`` executes its
  average per-step part, a label less dominated by tremor and tracking noise.

How it reads the SSIM (``ssim_feature``): ``"ssim"`` (default, the paper's) standardises
``e_t`` itself; ``"log_dissimilarity"`` (beyond the paper) standardises
``-log10(1 - e_t + 1e-4)``. An untouched sensor's binary image equals its first one
(``e_t = 1``, the feature 4); a tip resting on the desk changes a few of its pixels
(``e_t`` 0.99-0.999, the feature 2-3), an object's press many (0.8-0.95, about 1). So
standardised SSIM puts the desk about a tenth of a standard deviation from no touch, the
logarithm a standard deviation or more (``docs/RESULTS.md``, "The SSIM's log
dissimilarity", where it did not help the policy).

Action chunks (``chunk`` K > 1, after ACT's action chunking): the head predicts the targets
of the next K frames at once, ``(B, K * 12)``; :meth:`BCNet.decode` gives them as commands
``(B, K, 12)`` and :class:`~tactile_lfd.models.policy.Policy` blends the predictions that
successive chunks made for the same frame (temporal ensembling). A chunk has to agree with
itself over K frames, which smooths the single-frame noise of tremor and pauses in the
labels, and the ensemble averages the errors of K forward passes instead of following one.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import torch
from hydra.utils import instantiate
from omegaconf import DictConfig
from torch import nn

from tactile_lfd.models.losses import relative_position
from tactile_lfd.models.normalizer import Normalizer

PROPRIO_DIM = 12
ACTION_DIM = 12
TARGETS = ("delta", "absolute")
SSIM_FEATURES = ("ssim", "log_dissimilarity")
DISSIMILARITY_FLOOR = 1e-4
"""What ``log_dissimilarity`` adds to ``1 - e_t``: the feature of an untouched sensor is 4."""


class SsimNormalizer(Normalizer):
    """The SSIM's normaliser, standardising the SSIM or its log dissimilarity.

    Args:
        features: The number of sensors (2).
        log_dissimilarity: Standardise ``-log10(1 - e + DISSIMILARITY_FLOOR)`` instead of
            ``e`` (module docstring); :meth:`inverse` gives the SSIM back either way.
    """

    def __init__(self, features: int, log_dissimilarity: bool = False) -> None:
        super().__init__(features)
        self.log_dissimilarity = log_dissimilarity

    def feature(self, ssim: torch.Tensor) -> torch.Tensor:
        """What is standardised of ``ssim`` ``(B, 2)`` (same shape)."""
        if not self.log_dissimilarity:
            return ssim
        return -torch.log10(1.0 - ssim + DISSIMILARITY_FLOOR)

    def fit(self, data: torch.Tensor) -> SsimNormalizer:
        """Fit on the SSIM ``data`` ``(N, 2)``'s :meth:`feature`; returns self."""
        super().fit(self.feature(data))
        return self

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """The standardised :meth:`feature` of the SSIM ``x``."""
        return super().forward(self.feature(x))

    def inverse(self, x: torch.Tensor) -> torch.Tensor:
        """The SSIM whose standardised feature is ``x`` (undoes :meth:`forward`)."""
        feature = super().inverse(x)
        if not self.log_dissimilarity:
            return feature
        return 1.0 + DISSIMILARITY_FLOOR - torch.pow(10.0, -feature)


class BCNet(nn.Module):
    """Raw (latents, ssim, proprio) -> normalised target; normalisers are buffers.

    Args:
        fusion: A fusion module (``tactile_lfd.models.fusion``).
        head: A partial of a head class, called with ``input_shape`` (the fusion's).
        latent_shape: ``(C, L, L)`` of one sensor's latent maps.
        target: What the head predicts, one of :data:`TARGETS` (module docstring).
        step_fraction: With ``target="delta"``, the part of the displacement executed.
        chunk: Frames predicted per forward pass, K (module docstring).
        ssim_feature: How the SSIM is read, one of :data:`SSIM_FEATURES` (module docstring).

    Raises:
        ValueError: If ``target`` is not one of :data:`TARGETS`, ``step_fraction`` is out
            of range, ``chunk`` is below 1 or ``ssim_feature`` is not one of
            :data:`SSIM_FEATURES`.
    """

    def __init__(
        self,
        fusion: nn.Module,
        head: Callable[..., nn.Module],
        latent_shape: Sequence[int],
        target: str = "absolute",
        step_fraction: float = 1.0,
        chunk: int = 1,
        ssim_feature: str = "ssim",
    ) -> None:
        super().__init__()
        if ssim_feature not in SSIM_FEATURES:
            raise ValueError(f"policy.ssim_feature={ssim_feature!r}: expected one of "
                             f"{SSIM_FEATURES}")
        if target not in TARGETS:
            raise ValueError(f"policy.target={target!r}: expected one of {TARGETS}")
        if not 0.0 < step_fraction <= 1.0 or (step_fraction != 1.0 and target != "delta"):
            raise ValueError(f"policy.step_fraction={step_fraction}: must be in (0, 1], and "
                             "below 1 only with policy.target=delta")
        if chunk < 1:
            raise ValueError(f"policy.chunk={chunk}: must be at least 1")
        self.target, self.step_fraction, self.chunk = target, step_fraction, int(chunk)
        self.ssim_feature = ssim_feature
        self.fusion = fusion
        self.input_shape = tuple(fusion.output_shape(latent_shape, PROPRIO_DIM))
        self.head = head(input_shape=self.input_shape, output_dim=ACTION_DIM * self.chunk)
        self.latent_shape = tuple(latent_shape)
        self.latent_norm = Normalizer(latent_shape[0], dim=2)
        self.ssim_norm = SsimNormalizer(2, log_dissimilarity=ssim_feature == "log_dissimilarity")
        self.proprio_norm = Normalizer(PROPRIO_DIM)
        # targets and their relative positions are (B, K, features)
        self.action_norm = Normalizer(ACTION_DIM, dim=2)
        self.relative_norm = Normalizer(3, dim=2, pooled=True)

    @property
    def uses_tactile(self) -> bool:
        """Whether the fusion reads latents and SSIM (else they need not be computed)."""
        return self.fusion.uses_tactile

    @property
    def bottleneck_shape(self) -> tuple[int, ...]:
        """The head's narrowest representation, e.g. ``(1, 8, 8)``."""
        return tuple(self.head.bottleneck_shape)

    def targets(self, action: torch.Tensor, proprio: torch.Tensor) -> torch.Tensor:
        """The metric training targets of commands ``action`` ``(B, K, 12)``, same shape.

        ``action - proprio`` (``proprio`` ``(B, 12)``, the measured poses the chunk starts
        from) for the ``delta`` target, else ``action``.
        """
        return action - proprio[:, None] if self.target == "delta" else action

    def chunked(self, predicted: torch.Tensor) -> torch.Tensor:
        """Normalised predictions ``(B, K * 12)`` as ``(B, K, 12)``."""
        return predicted.unflatten(-1, (self.chunk, ACTION_DIM))

    def decode(self, predicted: torch.Tensor, proprio: torch.Tensor) -> torch.Tensor:
        """Absolute metric commands ``(B, K, 12)`` from normalised predictions ``(B, K * 12)``.

        Undoes the normalisation, then :meth:`targets` (adds ``step_fraction`` of the
        displacement to ``proprio`` ``(B, 12)`` for ``delta``).
        """
        target = self.action_norm.inverse(self.chunked(predicted))
        if self.target == "delta":
            return proprio[:, None] + self.step_fraction * target
        return target

    def fit_normalizers(self, batch: dict[str, torch.Tensor]) -> None:
        """Fit every normaliser on the training set ``batch``.

        ``batch`` has the keys of ``forward``, and ``action`` ``(N, K, 12)``.

        ``action_norm`` standardises the targets (:meth:`targets`) and ``relative_norm``
        their relative-position part, so both loss terms are in units of the targets' own
        spread.
        """
        if self.uses_tactile:
            self.latent_norm.fit(batch["latents"])
            self.ssim_norm.fit(batch["ssim"])
        self.proprio_norm.fit(batch["proprio"])
        targets = self.targets(batch["action"], batch["proprio"])
        self.action_norm.fit(targets)
        self.relative_norm.fit(relative_position(targets))

    def forward(
        self, latents: torch.Tensor, ssim: torch.Tensor, proprio: torch.Tensor
    ) -> torch.Tensor:
        """Predict normalised targets.

        Args:
            latents: ``(B, 2, C, L, L)`` left and right latent maps (``(B, 0)`` when the
                fusion uses no touch).
            ssim: ``(B, 2)`` SSIM differences.
            proprio: ``(B, 12)`` measured poses.

        Returns:
            ``(B, K * 12)`` normalised targets of the next K frames; :meth:`decode` makes
            them absolute commands.
        """
        if self.uses_tactile:
            latents, ssim = self.latent_norm(latents), self.ssim_norm(ssim)
        return self.head(self.fusion(latents, ssim, self.proprio_norm(proprio)))


def build_bc_net(cfg: DictConfig, latent_shape: Sequence[int]) -> BCNet:
    """The BC network of ``cfg.fusion`` and ``cfg.policy`` (normalisers unfitted).

    Args:
        cfg: A config with ``fusion.module`` and ``policy.{head, target, step_fraction,
            chunk, ssim_feature}`` (the composed config, or the sections a saved policy
            holds).
        latent_shape: ``(C, L, L)`` of one sensor's latent maps.
    """
    return BCNet(
        instantiate(cfg.fusion.module),
        instantiate(cfg.policy.head, _partial_=True),
        latent_shape,
        str(cfg.policy.target),
        cfg.policy.step_fraction,
        cfg.policy.chunk,
        str(cfg.policy.ssim_feature),
    )
