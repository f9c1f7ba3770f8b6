"""Reading checkpoints safely: tensors and plain containers, never code.

A checkpoint is a pickle, and a pickle can name any callable to run while it loads
(``os.system``, say). Every checkpoint this project reads therefore goes through
:func:`load_checkpoint`, which unpickles with ``torch.load(..., weights_only=True)``:
tensors, numbers, strings and the built-in containers load, anything else is refused before
it runs. Lightning's own loading (resuming ``trainer.fit``, ``validate``/``test`` from a
checkpoint path) is given ``weights_only=True`` for the same reason
(:mod:`tactile_lfd.models.training`). The checkpoints Lightning 2.6 writes for this
project's modules (weights, optimizer and loop states, the checkpoint callbacks' states,
the ``stage`` mark) hold nothing else, so no type is allowed beyond torch's defaults.

Self-describing checkpoints (a CAE stage checkpoint, a saved
:class:`~tactile_lfd.models.policy.Policy`) also hold the resolved config sections that
build their networks, as plain containers (:func:`plain_config`). Building from them
instantiates the classes their ``_target_`` entries name, so :func:`checked_config` first
refuses any target that is not a network class of :mod:`tactile_lfd.models` (an
``os.system`` there would otherwise run as surely as in a pickle).
"""

from __future__ import annotations

import pickle
import re
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

import torch
from hydra.utils import get_class
from omegaconf import DictConfig, OmegaConf
from torch import nn

from tactile_lfd.data.finite import NonFiniteError, require_finite

_MODEL_CLASS = re.compile(r"tactile_lfd\.models\.[a-z_]+\.[A-Za-z_]+")
"""The only form of ``_target_`` a checkpoint's config may hold: a class of a models module."""


class CheckpointError(ValueError):
    """A checkpoint that is refused (it would run code) or cannot be read (damaged)."""


class DamagedCheckpointError(CheckpointError):
    """A checkpoint that cannot be read: truncated, not a pickle, not a dict."""


def load_checkpoint(path: str | Path) -> dict[str, Any]:
    """The contents of the checkpoint at ``path``, unpickled without running code.

    Args:
        path: A file written by ``torch.save`` (a Lightning ``.ckpt`` or a state dict).

    Returns:
        What was saved (tensors mapped to the CPU).

    Raises:
        FileNotFoundError: If there is no file at ``path``.
        CheckpointError: If the file holds other objects than tensors and plain containers
            (refused, nothing of it runs), or :class:`DamagedCheckpointError` if it cannot
            be read (truncated, not a checkpoint, not a dict); the message names the path.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no checkpoint at {path}")
    try:
        contents = torch.load(path, map_location="cpu", weights_only=True)
    except pickle.UnpicklingError as error:
        reason = _unsafe_reason(error)
        if reason is None:  # not a call the pickle asks for: bytes that are no pickle
            raise _unreadable(path, error) from error
        raise CheckpointError(
            f"checkpoint {path} refused: it holds objects other than tensors and plain "
            f"containers, and loading it could run code ({reason})"
        ) from error
    except Exception as error:  # torch reports damage as RuntimeError, EOFError, KeyError...
        raise _unreadable(path, error) from error
    if not isinstance(contents, Mapping):
        raise _unreadable(path, TypeError(f"it holds a {type(contents).__name__}, not a dict"))
    return contents


def _unreadable(path: Path, error: BaseException) -> DamagedCheckpointError:
    return DamagedCheckpointError(f"checkpoint {path} cannot be read (truncated or not a "
                                  f"checkpoint): {type(error).__name__}: {error}")


def _unsafe_reason(error: pickle.UnpicklingError) -> str | None:
    """The line of torch's refusal that names what the pickle asked for (``None``: none)."""
    lines = [line for line in str(error).splitlines() if "GLOBAL" in line]
    return " ".join(lines) or None


def plain_config(node: DictConfig) -> dict[str, Any]:
    """``node`` resolved to plain containers (enums as their names): what a checkpoint holds."""
    return OmegaConf.to_container(node, resolve=True, enum_to_str=True)  # type: ignore[return-value]


def _targets(node: Any) -> Iterator[Any]:
    """Every ``_target_`` value in the nested mappings and lists of ``node``."""
    if isinstance(node, Mapping):
        if "_target_" in node:
            yield node["_target_"]
        for value in node.values():
            yield from _targets(value)
    elif isinstance(node, list):
        for value in node:
            yield from _targets(value)


def checked_config(
    contents: Mapping[str, Any], path: str | Path, allowed: tuple[type, ...]
) -> DictConfig:
    """The config a self-describing checkpoint holds, its targets checked before any is built.

    Args:
        contents: What :func:`load_checkpoint` read.
        path: The checkpoint's path (for messages).
        allowed: The base classes a ``_target_`` may name (say ``nn.Module``).

    Returns:
        ``contents["config"]`` as a ``DictConfig``.

    Raises:
        CheckpointError: If the checkpoint holds no config, or a ``_target_`` is not a class
            ``tactile_lfd.models.<module>.<Class>`` derived from one of ``allowed``.
    """
    config = contents.get("config")
    if not isinstance(config, Mapping):
        raise CheckpointError(
            f"checkpoint {path} holds no config (written before checkpoints described "
            "themselves, or not by this project): build it from a composed config instead"
        )
    for target in _targets(config):
        if not isinstance(target, str) or not _MODEL_CLASS.fullmatch(target):
            raise CheckpointError(f"checkpoint {path} refused: its config names {target!r}, "
                                  "not a class of tactile_lfd.models")
        try:
            cls = get_class(target)
        except Exception as error:  # hydra raises ImportError, ValueError, AttributeError
            raise CheckpointError(f"checkpoint {path}: {target!r} is not a class") from error
        if not issubclass(cls, allowed):
            raise CheckpointError(f"checkpoint {path} refused: {target!r} is not one of "
                                  f"{[c.__name__ for c in allowed]}")
    return OmegaConf.create(dict(config))


def net_weights(contents: Mapping[str, Any], path: str | Path) -> dict[str, torch.Tensor]:
    """The ``net`` of a training stage's checkpoint: its state dict without the ``net.`` prefix.

    Args:
        contents: What :func:`load_checkpoint` read.
        path: The checkpoint's path (for messages).

    Raises:
        CheckpointError: If ``contents`` has no ``state_dict`` (not a stage checkpoint).
    """
    if not isinstance(contents.get("state_dict"), Mapping):
        raise CheckpointError(f"checkpoint {path} is not a training stage's checkpoint: it has "
                              "no state_dict")
    prefix = "net."
    return {key[len(prefix):]: value for key, value in contents["state_dict"].items()
            if key.startswith(prefix)}


def load_weights(module: nn.Module, state: Mapping[str, Any], path: str | Path) -> None:
    """Load ``state`` into ``module``, refusing weights that are not finite or do not fit.

    Args:
        module: The network built from config.
        state: Its state dict, read from the file ``path``.
        path: The file (for messages).

    Raises:
        CheckpointError: Naming the file and the entry: a value that is not a tensor, a
            NaN or infinity, or a missing, unexpected or differently shaped entry.
    """
    for key, value in state.items():
        if not isinstance(value, torch.Tensor):
            raise CheckpointError(f"checkpoint {path}: {key!r} is a {type(value).__name__}, "
                                  "not a tensor")
        if value.is_floating_point():
            try:
                require_finite(value.detach().cpu().numpy(), f"checkpoint {path}: {key!r}")
            except NonFiniteError as error:
                raise CheckpointError(str(error)) from None
    try:
        module.load_state_dict(state)
    except RuntimeError as error:
        raise CheckpointError(f"checkpoint {path} does not fit {type(module).__name__}: "
                              f"{error}") from None
