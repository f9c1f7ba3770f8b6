"""The real config, composed once per set of overrides and process (tests' ``compose_cfg``).

Hydra's compose costs ~0.25 s a call on these CPUs, more than most tests' own work, and
many tests compose the same overrides, or the same ones but for a value or two.
:func:`composed` composes each tuple of overrides once and hands out deep copies, so a test
that changes its config changes no other test's; ``values`` sets plain values on the copy
as a ``key=value`` override would, without another compose.
"""

from __future__ import annotations

import copy
import functools
from collections.abc import Mapping
from typing import Any

from omegaconf import DictConfig, OmegaConf

from tactile_lfd.config import compose, validate


@functools.cache
def _composed_once(overrides: tuple[str, ...]) -> DictConfig:
    return compose(overrides)


def composed(*overrides: str, values: Mapping[str, Any] | None = None) -> DictConfig:
    """:func:`tactile_lfd.config.compose` of ``overrides``, cached: a fresh deep copy each call.

    A composition that fails is not cached: it composes and raises again on every call.
    Interpolations stay unresolved in the cache, so ``${oc.env:...}`` reads the environment
    of the moment a value is read, as in an uncached config.

    Args:
        *overrides: Hydra overrides, in the order given (another order is another entry).
        values: Dotted keys and the values to set after composing, e.g.
            ``{"eval.episodes": 4}``: what Hydra does with a ``key=value`` override
            (``OmegaConf.update(cfg, key, value, merge=True)`` on the typed, struct-mode
            config: a key not in the schema or a value of the wrong type raises), then
            :func:`~tactile_lfd.config.validate`. Group selections stay ``overrides``.

    Returns:
        A copy of the composed, validated config, the caller's to change.
    """
    cfg = copy.deepcopy(_composed_once(overrides))
    for key, value in (values or {}).items():
        OmegaConf.update(cfg, key, value, merge=True)
    return validate(cfg)
