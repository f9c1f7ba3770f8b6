"""Latent maps of a frozen encoder, computed once per (dataset, encoder) and cached.

The cache key joins a hash of the encoder's weights (its checkpoint's ``state_dict``, so
re-saving the same weights keeps the key) and a dataset key (by default a hash of the
episodes' names and tactile images, the only data latents depend on).
"""

from __future__ import annotations

import hashlib
import logging
import zipfile
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import torch
from torch import nn

from tactile_lfd.data.artifacts import cached_file
from tactile_lfd.data.atomic import commit, temp_path
from tactile_lfd.data.finite import require_finite
from tactile_lfd.data.processed import ProcessedEpisode
from tactile_lfd.models.cae import unit_input

log = logging.getLogger(__name__)


def state_dict_hash(module: nn.Module) -> str:
    """Hex digest of ``module``'s ``state_dict`` (names, dtypes, shapes and values)."""
    digest = hashlib.blake2b(digest_size=16)
    for name, tensor in sorted(module.state_dict().items()):
        array = tensor.detach().cpu().contiguous().numpy()
        digest.update(f"{name}:{array.dtype}:{array.shape};".encode())
        digest.update(array.tobytes())
    return digest.hexdigest()


def episodes_fingerprint(episodes: Sequence[ProcessedEpisode]) -> str:
    """Hex digest of the episodes' names and tactile images, in order."""
    digest = hashlib.blake2b(digest_size=16)
    for episode in episodes:
        digest.update(f"{episode.name}:{episode.tactile.shape};".encode())
        digest.update(np.ascontiguousarray(episode.tactile).tobytes())
    return digest.hexdigest()


@torch.no_grad()
def encode_episodes(
    encoder: nn.Module, episodes: Sequence[ProcessedEpisode], batch_size: int = 256
) -> list[np.ndarray]:
    """Encode every tactile frame of every episode with ``encoder.encode``.

    Args:
        encoder: A module with ``encode(images (B, 1, S, S)) -> (B, C, L, L)``, e.g.
            :class:`~tactile_lfd.models.cae.ConvAutoencoder`; used in eval mode, on its
            device.
        episodes: Episodes with ``tactile`` ``(T, 2, S, S)`` (binary ``{0, 1}``, or grey
            levels in ``[0, 1]``).
        batch_size: Frames encoded at once.

    Returns:
        One float32 array ``(T, 2, C, L, L)`` per episode, in order.
    """
    was_training = encoder.training
    encoder.eval()
    device = next(encoder.parameters()).device
    out = []
    for episode in episodes:
        frames = torch.from_numpy(np.ascontiguousarray(episode.tactile)).flatten(0, 1)
        chunks = [
            encoder.encode(unit_input(chunk[:, None].to(device))).cpu()
            for chunk in frames.split(batch_size)
        ]
        latents = torch.cat(chunks)
        out.append(latents.view(len(episode.time), 2, *latents.shape[1:]).numpy())
    encoder.train(was_training)
    return out


def _check_stored(
    path: Path, episodes: Sequence[ProcessedEpisode], latent_shape: Sequence[int] | None
) -> None:
    """Check that the cached file ``path`` holds finite latents of every episode, in shape.

    Raises:
        ValueError: Naming the file (and the episode) if it cannot be read, lacks an
            episode, or an episode's latents are not ``(T, 2, *latent_shape)`` or finite
            (:class:`~tactile_lfd.data.finite.NonFiniteError`).
    """
    try:
        stored = np.load(path)  # allow_pickle=False: an object array is refused
    except (OSError, EOFError, ValueError, zipfile.BadZipFile) as error:
        raise ValueError(f"{path} cannot be read: {type(error).__name__}: {error}") from None
    with stored:
        missing = [e.name for e in episodes if e.name not in stored.files]
        if missing:
            raise ValueError(f"{path} lacks the latents of episodes {missing}")
        for episode in episodes:
            try:
                latents = stored[episode.name]
            except (OSError, EOFError, ValueError, zipfile.BadZipFile) as error:
                raise ValueError(f"{path}: episode {episode.name!r} cannot be read: "
                                 f"{type(error).__name__}: {error}") from None
            expected = (len(episode.time), 2, *(latent_shape or latents.shape[2:]))
            if latents.shape != expected or latents.dtype.kind != "f":
                raise ValueError(f"{path}: episode {episode.name!r}: latents of shape "
                                 f"{latents.shape} ({latents.dtype}), expected {expected}")
            require_finite(latents, f"{path}: episode {episode.name!r}")


def cached_latents(
    encoder: nn.Module,
    episodes: Sequence[ProcessedEpisode],
    cache_dir: str | Path,
    dataset_key: str | None = None,
    batch_size: int = 256,
    lock_timeout: float | None = None,
) -> tuple[list[np.ndarray], bool]:
    """:func:`encode_episodes`, read from or written to ``cache_dir`` (atomically, once).

    Args:
        encoder: As for :func:`encode_episodes`.
        episodes: As for :func:`encode_episodes`.
        cache_dir: Folder of ``<encoder hash>-<dataset key>.npz`` files.
        dataset_key: Identifies the episodes; :func:`episodes_fingerprint` when ``None``.
        batch_size: Frames encoded at once.
        lock_timeout: Seconds to wait for another process computing the same file
            (``None``: for ever).

    A cached file that cannot be read, lacks an episode, holds latents of another shape or
    a NaN or infinity is logged (naming it, the episode and the first bad index) and
    computed again; latents computed non-finite are never written.

    Returns:
        The latents (as :func:`encode_episodes`) and whether they came from the cache.

    Raises:
        NonFiniteError: If the encoder gives a NaN or infinity (naming the episode).
    """
    key = dataset_key or episodes_fingerprint(episodes)
    path = Path(cache_dir) / f"{state_dict_hash(encoder)}-{key}.npz"
    names = [episode.name for episode in episodes]
    computed: list[np.ndarray] = []

    def holds_these_episodes(path: Path) -> bool:
        try:
            _check_stored(path, episodes, getattr(encoder, "latent_shape", None))
        except ValueError as error:
            log.warning("recomputing the latents: %s", error)
            return False
        return True

    def write(path: Path) -> None:
        computed.extend(encode_episodes(encoder, episodes, batch_size))
        for name, latents in zip(names, computed, strict=True):
            require_finite(latents, f"latents of episode {name!r} (encoder {path.stem})")
        tmp = temp_path(path)
        with open(tmp, "wb") as f:
            np.savez(f, **dict(zip(names, computed, strict=True)))
        commit(tmp, path)
        log.info("latents cached in %s", path)

    if not cached_file(path, write, reusable=holds_these_episodes, lock_timeout=lock_timeout):
        return computed, False
    log.info("latents from cache %s", path)
    with np.load(path) as stored:
        return [stored[name] for name in names], True
