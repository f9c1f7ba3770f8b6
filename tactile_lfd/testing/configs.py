"""The real config, composed once per set of overrides and process (tests' ``compose_cfg``).

Hydra's compose costs ~0.25 s a call on these CPUs, more than most tests' own work, and
many tests compose the same overrides. :func:`composed` composes each tuple of overrides
once and hands out deep copies, so a test that changes its config changes no other test's.
"""

from __future__ import annotations

import copy
import functools

from omegaconf import DictConfig

from tactile_lfd.config import compose


@functools.cache
def _composed_once(overrides: tuple[str, ...]) -> DictConfig:
    return compose(overrides)


def composed(*overrides: str) -> DictConfig:
    """:func:`tactile_lfd.config.compose` of ``overrides``, cached: a fresh deep copy each call.

    A composition that fails is not cached: it composes and raises again on every call.
    Interpolations stay unresolved in the cache, so ``${oc.env:...}`` reads the environment
    of the moment a value is read, as in an uncached config.

    Args:
        *overrides: Hydra overrides, in the order given (another order is another entry).

    Returns:
        A copy of the composed, validated config, the caller's to change.
    """
    return copy.deepcopy(_composed_once(overrides))
