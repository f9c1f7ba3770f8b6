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
"""

from __future__ import annotations

import pickle
from pathlib import Path
from typing import Any

import torch


class CheckpointError(ValueError):
    """A checkpoint that is refused (it would run code) or cannot be read (damaged)."""


def load_checkpoint(path: str | Path) -> dict[str, Any]:
    """The contents of the checkpoint at ``path``, unpickled without running code.

    Args:
        path: A file written by ``torch.save`` (a Lightning ``.ckpt`` or a state dict).

    Returns:
        What was saved (tensors mapped to the CPU).

    Raises:
        FileNotFoundError: If there is no file at ``path``.
        CheckpointError: If the file holds other objects than tensors and plain containers
            (refused, nothing of it runs) or cannot be read (truncated, not a checkpoint);
            the message names the path.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no checkpoint at {path}")
    try:
        return torch.load(path, map_location="cpu", weights_only=True)
    except pickle.UnpicklingError as error:
        raise CheckpointError(
            f"checkpoint {path} refused: it holds objects other than tensors and plain "
            f"containers, and loading it could run code ({_unsafe_reason(error)})"
        ) from error
    except Exception as error:  # torch reports damage as RuntimeError, EOFError, KeyError...
        raise CheckpointError(
            f"checkpoint {path} cannot be read (truncated or not a checkpoint): "
            f"{type(error).__name__}: {error}"
        ) from error


def _unsafe_reason(error: pickle.UnpicklingError) -> str:
    """The line of torch's refusal that names what the pickle asked for."""
    lines = [line for line in str(error).splitlines() if "GLOBAL" in line]
    return " ".join(lines) or str(error).splitlines()[0]
