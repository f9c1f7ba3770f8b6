"""Lightning DataModules over lists of ``ProcessedEpisode``, split BY EPISODE.

Frames of one episode are strongly correlated, so a frame-level split would leak: every
split here assigns whole episodes to train, val or test (:func:`split_by_episode`).
Shuffling uses :class:`EpochShuffle`, a permutation seeded by (seed, epoch), so a run
resumed from a checkpoint sees the same batches as an uninterrupted one.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from functools import cached_property
from typing import Any

import numpy as np
import pytorch_lightning as pl
import torch
from torch.utils.data import DataLoader, Dataset, Sampler

from tactile_lfd.data.processed import ProcessedEpisode
from tactile_lfd.models.cae import unit_input
from tactile_lfd.models.schema import SplitConfig
from tactile_lfd.models.tactile_stream import LiveTactile


def pinned(pin_memory: bool | None, accelerator: str) -> bool:
    """Whether the loaders pin their batches in page-locked memory (for a GPU).

    Args:
        pin_memory: ``train.pin_memory``; ``None``: when ``accelerator`` trains on a GPU.
        accelerator: ``trainer.accelerator``: ``gpu`` and ``cuda`` do, ``auto`` where CUDA
            is present.
    """
    if pin_memory is not None:
        return pin_memory
    return accelerator in ("gpu", "cuda") or (accelerator == "auto" and torch.cuda.is_available())


def split_by_episode(
    names: Sequence[str], val_fraction: float, test_fraction: float, seed: int
) -> dict[str, list[str]]:
    """Assign whole episodes to ``train``/``val``/``test``, reproducibly.

    A split with a positive fraction gets at least one episode; train keeps the rest.

    Raises:
        ValueError: If no episode would be left for training.
    """
    order = [names[i] for i in np.random.default_rng(seed).permutation(len(names))]
    counts = [
        int(max(1, round(f * len(names)))) if f > 0 else 0 for f in (val_fraction, test_fraction)
    ]
    if sum(counts) >= len(names):
        raise ValueError(
            f"{len(names)} episodes cannot be split into train, val "
            f"({val_fraction}) and test ({test_fraction}) by episode"
        )
    n_val, n_test = counts
    return {
        "val": order[:n_val],
        "test": order[n_val : n_val + n_test],
        "train": order[n_val + n_test :],
    }


def heldout_split(names: Sequence[str], heldout: Sequence[str]) -> dict[str, list[str]]:
    """Train on every episode not in ``heldout``; ``heldout`` alternates val, test, val, ...

    Raises:
        ValueError: If a held-out name is not among ``names``, or nothing is left to train.
    """
    missing = sorted(set(heldout) - set(names))
    if missing:
        raise ValueError(f"held-out episodes {missing} are not among the episodes")
    train = [n for n in names if n not in set(heldout)]
    if not train:
        raise ValueError(f"all {len(names)} episodes are held out: none is left for training")
    return {"val": list(heldout[::2]), "test": list(heldout[1::2]), "train": train}


def select_kinds(
    episodes: Sequence[ProcessedEpisode], kinds: Sequence[str]
) -> list[ProcessedEpisode]:
    """The episodes whose ``kind`` is in ``kinds``.

    Raises:
        ValueError: If there are none.
    """
    chosen = [e for e in episodes if e.kind in kinds]
    if not chosen:
        raise ValueError(f"no episode of kind {list(kinds)} among {len(episodes)} episodes")
    return chosen


class EpochShuffle(Sampler[int]):
    """A random permutation of ``range(n)`` per epoch, seeded by ``(seed, epoch)``.

    Lightning calls :meth:`set_epoch` before each epoch (as for a ``DistributedSampler``).
    """

    def __init__(self, n: int, seed: int) -> None:
        self.n, self.seed, self.epoch = n, seed, 0

    def set_epoch(self, epoch: int) -> None:
        """Select the permutation of ``epoch``."""
        self.epoch = epoch

    def __iter__(self) -> Iterator[int]:
        generator = torch.Generator().manual_seed(self.seed * 100_003 + self.epoch)
        return iter(torch.randperm(self.n, generator=generator).tolist())

    def __len__(self) -> int:
        return self.n


class EpisodeDataModule(pl.LightningDataModule):
    """Split episodes by episode and serve each split's dataset (built on first use).

    Subclasses define :meth:`make_dataset`.

    Args:
        episodes: The episodes to split (already of the wanted kinds).
        split: Fractions and seed of :func:`split_by_episode`.
        batch_size: Batch size of every loader.
        num_workers: DataLoader workers (persistent when above 0).
        pin_memory: Batches in page-locked memory (for a GPU).
        heldout: Names of episodes never trained on, which then make val and test
            (:func:`heldout_split`) instead of the random split's fractions.
    """

    def __init__(
        self,
        episodes: Sequence[ProcessedEpisode],
        split: SplitConfig,
        batch_size: int,
        num_workers: int = 0,
        heldout: Sequence[str] = (),
        pin_memory: bool = False,
    ) -> None:
        super().__init__()
        self.episodes = list(episodes)
        self.batch_size, self.num_workers, self.seed = batch_size, num_workers, split.seed
        self.pin_memory = pin_memory
        names = [e.name for e in self.episodes]
        self.split_names = (
            heldout_split(names, heldout) if heldout
            else split_by_episode(names, split.val_fraction, split.test_fraction, split.seed)
        )

    @cached_property
    def datasets(self) -> dict[str, Dataset]:
        """``train``, ``val`` and ``test`` datasets."""
        index = {e.name: i for i, e in enumerate(self.episodes)}
        return {
            part: self.make_dataset([index[n] for n in names])
            for part, names in self.split_names.items()
        }

    def make_dataset(self, indices: list[int]) -> Dataset:
        """The dataset of the episodes at ``indices``."""
        raise NotImplementedError

    def _loader(self, part: str, shuffle: bool) -> DataLoader:
        dataset = self.datasets[part]
        return DataLoader(
            dataset,
            batch_size=self.batch_size,
            sampler=EpochShuffle(len(dataset), self.seed) if shuffle else None,
            num_workers=self.num_workers,
            persistent_workers=self.num_workers > 0,
            pin_memory=self.pin_memory,
        )

    def train_dataloader(self) -> DataLoader:
        """Shuffled training batches."""
        return self._loader("train", shuffle=True)

    def val_dataloader(self) -> DataLoader:
        """Validation batches, in order."""
        return self._loader("val", shuffle=False)

    def test_dataloader(self) -> DataLoader:
        """Test batches, in order (empty without a test fraction)."""
        return self._loader("test", shuffle=False)


class TactileFrames(Dataset):
    """Every tactile frame of both sensors: items ``(1, S, S)`` float32 in ``[0, 1]``."""

    def __init__(self, episodes: Sequence[ProcessedEpisode]) -> None:
        self.episodes = list(episodes)
        self.index = [
            (i, t, side)
            for i, e in enumerate(self.episodes)
            for t in range(len(e.time))
            for side in (0, 1)
        ]

    def __len__(self) -> int:
        return len(self.index)

    def __getitem__(self, item: int) -> torch.Tensor:
        i, t, side = self.index[item]
        return unit_input(torch.from_numpy(self.episodes[i].tactile[t, side][None]))


class TactileFramesDataModule(EpisodeDataModule):
    """The CAE's data: tactile frames of the given episodes, split by episode."""

    def make_dataset(self, indices: list[int]) -> Dataset:
        """Frames of the episodes at ``indices``."""
        return TactileFrames([self.episodes[i] for i in indices])

    @property
    def image_size(self) -> int:
        """Side ``S`` of the images."""
        return self.episodes[0].tactile.shape[-1]


def action_chunks(action: np.ndarray, chunk: int) -> np.ndarray:
    """The commands of frames ``t .. t + chunk - 1`` for every frame ``t``.

    Args:
        action: ``(T, 12)`` one episode's commands.
        chunk: Frames per chunk, K.

    Returns:
        ``(T, K, 12)``; a chunk that runs past the episode's end repeats its last command
        (the robot holds it).
    """
    frames = np.minimum(np.arange(len(action))[:, None] + np.arange(chunk), len(action) - 1)
    return action[frames]


class StateActionPairs(Dataset):
    """``(s_t, a_t)`` pairs: dict items ``latents``, ``ssim``, ``proprio``, ``action``.

    ``latents`` is ``(2, C, L, L)``, or ``(0,)`` when the fusion uses no touch; ``action``
    is ``(K, 12)``, the commands of a chunk of K frames starting at ``t``.
    """

    def __init__(self, arrays: dict[str, torch.Tensor]) -> None:
        self.arrays = arrays

    def __len__(self) -> int:
        return len(self.arrays["action"])

    def __getitem__(self, item: int) -> dict[str, torch.Tensor]:
        return {key: value[item] for key, value in self.arrays.items()}


class DemoDataModule(EpisodeDataModule):
    """The BC data: demonstrations' states (through the tactile stream) and actions.

    Args:
        episodes: The demonstrations.
        latents: One ``(T, 2, C, L, L)`` array per episode (``encode_episodes``), or
            ``None`` when the policy uses no touch.
        tactile: The tactile stream applied to each episode's latents and SSIM.
        *args: As for :class:`EpisodeDataModule`.
        chunk: Frames of commands per sample, K (:func:`action_chunks`).
        **kwargs: As for :class:`EpisodeDataModule`.
    """

    def __init__(
        self,
        episodes: Sequence[ProcessedEpisode],
        latents: Sequence[np.ndarray] | None,
        tactile: LiveTactile,
        *args: Any,
        chunk: int = 1,
        **kwargs: Any,
    ) -> None:
        super().__init__(episodes, *args, **kwargs)
        self.latents, self.tactile, self.chunk = latents, tactile, chunk

    def make_dataset(self, indices: list[int]) -> StateActionPairs:
        """Pairs of the episodes at ``indices``, concatenated (none: empty arrays)."""
        parts = [self._episode_arrays(i) for i in indices] or [
            {key: value[:0] for key, value in self._episode_arrays(0).items()}
        ]
        return StateActionPairs({key: torch.cat([p[key] for p in parts]) for key in parts[0]})

    def _episode_arrays(self, i: int) -> dict[str, torch.Tensor]:
        episode = self.episodes[i]
        if self.latents is None:
            latents = np.zeros((len(episode.time), 0), np.float32)
            ssim = episode.ssim
        else:
            latents, ssim = self.tactile.episode(self.latents[i], episode.ssim)
        arrays = {
            "latents": latents,
            "ssim": ssim,
            "proprio": episode.proprio,
            "action": action_chunks(episode.action, self.chunk),
        }
        return {k: torch.as_tensor(np.array(v, np.float32)) for k, v in arrays.items()}

    def train_arrays(self) -> dict[str, torch.Tensor]:
        """The whole training split as tensors (to fit the normalisers)."""
        return self.datasets["train"].arrays
