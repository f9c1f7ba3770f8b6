"""LightningModules of the two training stages: the CAE and the BC network."""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any

import pytorch_lightning as pl
import torch
import torch.nn.functional as F  # noqa: N812
from torchmetrics.functional import structural_similarity_index_measure

from tactile_lfd.models.bc_net import BCNet
from tactile_lfd.models.cae import ConvAutoencoder
from tactile_lfd.models.losses import BCLoss, bc_loss

OptimizerFactory = Callable[[Iterable[torch.nn.Parameter]], torch.optim.Optimizer]
LR_SCHEDULES = ("constant", "cosine")
"""The learning-rate schedules of :class:`StageModule` (``policy.lr_schedule``)."""


class NonFiniteLossError(FloatingPointError):
    """A training stage's loss became NaN or infinite: the stage stops there."""


class StageModule(pl.LightningModule):
    """A module that trains ``net`` with ``optimizer`` and marks its checkpoints with its stage.

    The mark (``checkpoint["stage"]``) lets ``train.resume=<file>.ckpt`` find its stage.
    ``monitor`` is the validation metric that picks the best checkpoint.

    Every loss goes through :meth:`finite` before it is logged or optimised: the first NaN
    or infinity (training, validation or test) raises :class:`NonFiniteLossError`, so no
    later step, epoch-end checkpoint or result is made from it.

    Args:
        net: The network trained.
        optimizer: Partial optimizer.
        config: Plain config sections that build ``net``, saved as ``checkpoint["config"]``
            so that the checkpoint describes itself (``ConvAutoencoder.from_checkpoint``).
        lr_schedule: One of :data:`LR_SCHEDULES`: ``constant`` keeps the optimizer's
            learning rate; ``cosine`` anneals it to 0 over the trainer's ``max_epochs``
            (``CosineAnnealingLR``, stepped each epoch; its state is in the checkpoints and
            a resumed training restores it, the ``max_epochs`` it started with included).
    """

    stage: str
    monitor = "val/loss"

    def __init__(
        self,
        net: torch.nn.Module,
        optimizer: OptimizerFactory,
        config: Mapping[str, Any] | None = None,
        lr_schedule: str = "constant",
    ) -> None:
        super().__init__()
        if lr_schedule not in LR_SCHEDULES:
            raise ValueError(f"lr_schedule={lr_schedule!r}: expected one of {LR_SCHEDULES}")
        self.net = net
        self.optimizer_factory = optimizer
        self.config = config
        self.lr_schedule = lr_schedule

    def configure_optimizers(self) -> torch.optim.Optimizer | dict[str, Any]:
        """The configured optimizer over all parameters, with its schedule if one is set."""
        optimizer = self.optimizer_factory(self.parameters())
        if self.lr_schedule == "constant":
            return optimizer
        schedule = torch.optim.lr_scheduler.CosineAnnealingLR(
            optimizer, T_max=max(1, self.trainer.max_epochs))
        return {"optimizer": optimizer, "lr_scheduler": {"scheduler": schedule,
                                                         "interval": "epoch"}}

    def on_save_checkpoint(self, checkpoint: dict[str, Any]) -> None:
        """Record the stage (and the config, if given) in the checkpoint."""
        checkpoint["stage"] = self.stage
        if self.config is not None:
            checkpoint["config"] = dict(self.config)

    def finite(self, loss: torch.Tensor, part: str, batch_idx: int) -> torch.Tensor:
        """``loss`` (a scalar) if it is finite.

        Args:
            loss: The batch's loss.
            part: ``train``, ``val`` or ``test``.
            batch_idx: The batch's index in its epoch.

        Raises:
            NonFiniteLossError: Naming the stage, the part, the optimiser step, the epoch
                and the batch.
        """
        if not bool(torch.isfinite(loss.detach()).all()):
            raise NonFiniteLossError(
                f"stage {self.stage}: the {part} loss is {loss.item()} at step "
                f"{self.global_step} (epoch {self.current_epoch}, batch {batch_idx}); "
                "training stopped, nothing of it is saved as complete (a NaN in the data, "
                "or a learning rate too high?)"
            )
        return loss


class CAEModule(StageModule):
    """Trains a :class:`ConvAutoencoder` with the BCE reconstruction loss (equation 2).

    Logs ``train/loss``, and ``val/`` (``test/``) ``loss``, ``mse`` and ``ssim`` between the
    input and the reconstruction ``sigmoid(logits)``. Batches are images ``(B, 1, S, S)``.
    """

    stage = "cae"
    net: ConvAutoencoder

    def training_step(self, images: torch.Tensor, batch_idx: int) -> torch.Tensor:
        """BCE of one batch."""
        loss = F.binary_cross_entropy_with_logits(self.net(images), images)
        loss = self.finite(loss, "train", batch_idx)
        self.log("train/loss", loss, prog_bar=True, batch_size=len(images))
        return loss

    def _evaluate(self, images: torch.Tensor, part: str, batch_idx: int) -> None:
        logits = self.net(images)
        reconstruction = torch.sigmoid(logits.float())
        loss = F.binary_cross_entropy_with_logits(logits, images)
        metrics = {
            "loss": self.finite(loss, part, batch_idx),
            "mse": F.mse_loss(reconstruction, images),
            "ssim": structural_similarity_index_measure(reconstruction, images, data_range=1.0),
        }
        self.log_dict(
            {f"{part}/{k}": v for k, v in metrics.items()},
            prog_bar=part == "val",
            batch_size=len(images),
            sync_dist=True,
        )

    def validation_step(self, images: torch.Tensor, batch_idx: int) -> None:
        """Validation metrics of one batch."""
        self._evaluate(images, "val", batch_idx)

    def test_step(self, images: torch.Tensor, batch_idx: int) -> None:
        """Test metrics of one batch."""
        self._evaluate(images, "test", batch_idx)


class BCModule(StageModule):
    """Trains a :class:`BCNet` with :func:`~tactile_lfd.models.losses.bc_loss`.

    Logs ``train/loss``, and ``<part>/loss``, ``<part>/loss_action`` and
    ``<part>/loss_relative`` (over the whole chunk), and ``<part>/loss_next`` (the loss of
    the chunk's first frame only: the next command, what a chunk of 1 predicts) for
    ``part`` in val, test (each ``self.log`` costs about as
    much as a forward pass of this small network, so training logs one). Batches are dicts
    of ``latents`` ``(B, 2, C, L, L)``, ``ssim`` ``(B, 2)``, ``proprio`` ``(B, 12)`` and
    ``action`` ``(B, K, 12)`` (the commands of the next K frames, :attr:`BCNet.chunk`).

    State noise (training batches only): each measured pose is perturbed by Gaussian noise
    of ``state_noise`` stds, ``[position (m), rotation vector (rad)]``, before it enters
    the network and the target (:meth:`BCNet.targets`): with the ``delta`` target the
    label becomes "the demonstrated command, from where the noise put the tip", so the
    network learns to steer back onto the demonstrated path instead of integrating its
    errors; with the ``absolute`` target it cannot copy its proprio input.

    Args:
        net: The BC network, normalisers fitted.
        optimizer: Partial optimizer.
        lambda_rel: Weight of the relative-position term.
        state_noise: ``(2,)`` stds of the training perturbation of the measured poses.
        monitor: The validation metric that picks the best checkpoint: ``val/loss_next``
            (the next command's loss; a long chunk's later frames forecast the expert's
            timing, which one validation demonstration cannot judge, and overfit within a
            few epochs) or ``val/loss`` (the whole chunk's).
        lr_schedule: The learning rate's schedule (:class:`StageModule`).
    """

    stage = "bc"
    net: BCNet

    def __init__(
        self,
        net: BCNet,
        optimizer: OptimizerFactory,
        lambda_rel: float,
        state_noise: Sequence[float] = (0.0, 0.0),
        monitor: str = "val/loss_next",
        lr_schedule: str = "constant",
    ) -> None:
        super().__init__(net, optimizer, lr_schedule=lr_schedule)
        self.monitor = monitor
        self.lambda_rel = lambda_rel
        position, rotation = (float(v) for v in state_noise)
        self.register_buffer(
            "state_noise", torch.tensor(([position] * 3 + [rotation] * 3) * 2), persistent=False
        )

    def _perturbed(self, batch: dict[str, torch.Tensor]) -> dict[str, torch.Tensor]:
        """``batch`` with its ``proprio`` ``(B, 12)`` perturbed by the state noise."""
        if not bool(self.state_noise.any()):
            return batch
        noise = torch.randn_like(batch["proprio"]) * self.state_noise
        return {**batch, "proprio": batch["proprio"] + noise}

    def _predict(self, batch: dict[str, torch.Tensor]) -> tuple[torch.Tensor, torch.Tensor]:
        """Normalised predictions and metric targets of ``batch``, both ``(B, K, 12)``."""
        predicted = self.net.chunked(self.net(batch["latents"], batch["ssim"], batch["proprio"]))
        return predicted.float(), self.net.targets(batch["action"], batch["proprio"])

    def _loss(self, predicted: torch.Tensor, target: torch.Tensor) -> BCLoss:
        return bc_loss(
            predicted, target, self.net.action_norm, self.net.relative_norm, self.lambda_rel
        )

    def _evaluate(self, batch: dict[str, torch.Tensor], part: str, batch_idx: int) -> None:
        predicted, target = self._predict(batch)
        loss = self._loss(predicted, target)
        self.log_dict(
            {
                f"{part}/loss": self.finite(loss.total, part, batch_idx),
                f"{part}/loss_action": loss.action,
                f"{part}/loss_relative": loss.relative,
                f"{part}/loss_next": self._loss(predicted[:, :1], target[:, :1]).total,
            },
            prog_bar=part == "val",
            batch_size=len(batch["action"]),
            sync_dist=True,
        )

    def training_step(self, batch: dict[str, torch.Tensor], batch_idx: int) -> torch.Tensor:
        """Loss of one batch, its measured poses perturbed by the state noise."""
        loss = self._loss(*self._predict(self._perturbed(batch))).total
        loss = self.finite(loss, "train", batch_idx)
        self.log("train/loss", loss, prog_bar=True, batch_size=len(batch["action"]))
        return loss

    def validation_step(self, batch: dict[str, torch.Tensor], batch_idx: int) -> None:
        """Validation losses of one batch."""
        self._evaluate(batch, "val", batch_idx)

    def test_step(self, batch: dict[str, torch.Tensor], batch_idx: int) -> None:
        """Test losses of one batch."""
        self._evaluate(batch, "test", batch_idx)
