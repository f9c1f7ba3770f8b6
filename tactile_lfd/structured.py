"""Config nodes as the dataclasses of their schemas (no project imports: any module may use it).

:func:`to_dataclass` is the one way a composed node (or a plain mapping, or ``None``) becomes a
schema dataclass, e.g. ``to_dataclass(cfg.tactile, TactipConfig)``: unknown keys and wrong
types fail with OmegaConf's message naming the key, and the schema's defaults fill the rest.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar

from omegaconf import DictConfig, OmegaConf

T = TypeVar("T")


def to_dataclass(node: DictConfig | Mapping[str, Any] | T | None, cls: type[T]) -> T:
    """``node`` as a checked ``cls``, interpolations resolved and defaults filled in.

    Args:
        node: ``None`` (``cls()``), an instance of ``cls`` (returned as is), a config node
            (resolved against its own root first) or a mapping of field values.
        cls: A dataclass schema.

    Returns:
        The instance of ``cls``; nested schema fields are dataclasses too.

    Raises:
        omegaconf.errors.ConfigKeyError: On a key ``cls`` has no field for.
        omegaconf.errors.ValidationError: On a value of the wrong type.
    """
    if node is None:
        return cls()
    if isinstance(node, cls):
        return node
    if isinstance(node, DictConfig):
        node = OmegaConf.to_container(node, resolve=True)
    return OmegaConf.to_object(OmegaConf.merge(OmegaConf.structured(cls), node))


def without_defaults(section: Mapping[str, Any], defaults: Mapping[str, Any]) -> dict[str, Any]:
    """``section`` without those of ``defaults``' keys that hold their default value.

    For cache keys: schema fields added later leave the keys of every config that keeps
    them at their defaults as they were. A mapping in ``defaults`` applies to the nested
    section of that name (``{"params": {"pitch": 0.0}}``).
    """
    out: dict[str, Any] = {}
    for key, value in section.items():
        default = defaults.get(key, _ABSENT)
        if isinstance(default, Mapping) and isinstance(value, Mapping):
            out[key] = without_defaults(value, default)
        elif value != default:
            out[key] = value
    return out


_ABSENT = object()


def without_unset(section: Mapping[str, Any], keys: tuple[str, ...]) -> dict[str, Any]:
    """``section`` without those of ``keys`` whose value is ``None``.

    For cache keys: a schema field added later with a ``None`` default (``robot.arm``) leaves
    the keys of every config that does not set it as they were.
    """
    return {k: v for k, v in section.items() if not (k in keys and v is None)}
