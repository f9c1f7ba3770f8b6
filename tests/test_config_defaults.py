"""One home for every default: the dataclass schemas; YAML options hold only their deltas.

Each YAML file under ``conf/`` is composed through the real config (selecting that option)
and each of its leaves is compared with the default of the schema that types its node: a
leaf equal to that default restates it and fails, naming the file and the key. A value set
alike in every option of a group is a group-wide default and belongs in the schema too.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from omegaconf import DictConfig, OmegaConf

from tactile_lfd.config import CONF_DIR

NOT_OURS = ("hydra",)
"""Folders of ``conf/`` typed by Hydra's own or its plugins' schemas."""
NO_DEFAULT = object()


def _files() -> list[Path]:
    return sorted(p for p in CONF_DIR.rglob("*.yaml")
                  if p.relative_to(CONF_DIR).parts[0] not in NOT_OURS)


def _selection(path: Path) -> tuple[list[str], str]:
    """The overrides that select ``path`` and the package its keys are relative to."""
    rel = path.relative_to(CONF_DIR).with_suffix("")
    if rel.parts == ("config",):
        return [], ""
    group, option = "/".join(rel.parts[:-1]), rel.parts[-1]
    overrides = [] if group == "policy/combination" else [f"{group}={option}"]
    if group == "policy":  # each fusion brings its head: pair the head with a fusion taking it
        overrides.append("fusion=tile" if option == "conv_fcn" else "fusion=flatten")
    header = path.read_text().splitlines()[:1]
    return overrides, "" if header == ["# @package _global_"] else group.replace("/", ".")


def _leaves(node: Any, prefix: str = "") -> list[tuple[str, Any]]:
    if isinstance(node, dict) and node:
        return [leaf for k, v in node.items() if k != "defaults"
                for leaf in _leaves(v, f"{prefix}.{k}" if prefix else str(k))]
    return [(prefix, node)] if prefix else []


def _inherited(path: Path) -> dict[str, Any]:
    """The leaves ``path`` inherits from the sibling options its defaults list names."""
    leaves: dict[str, Any] = {}
    for entry in OmegaConf.load(path).get("defaults", []):
        parent = path.with_name(f"{entry}.yaml") if isinstance(entry, str) else None
        if parent is not None and parent.exists():
            raw = OmegaConf.to_container(OmegaConf.load(parent), resolve=False)
            leaves.update({**_inherited(parent), **dict(_leaves(raw))})
    return leaves


def _schema_default(cfg: DictConfig, key: str) -> Any:
    """The default of ``key`` in the dataclass that types its deepest typed ancestor."""
    parts, node, typed = key.split("."), cfg, None
    for depth, part in enumerate(parts[:-1]):
        node = node._get_node(part) if isinstance(node, DictConfig) else None
        if not isinstance(node, DictConfig):
            break
        cls = OmegaConf.get_type(node)
        if dataclasses.is_dataclass(cls):
            typed = (cls, parts[depth + 1:])
    if typed is None:
        cls, rest = OmegaConf.get_type(cfg), parts
    else:
        cls, rest = typed
    node = OmegaConf.structured(cls)
    for part in rest:
        if not isinstance(node, DictConfig) or part not in node:
            return NO_DEFAULT
        node = node._get_node(part)
    if OmegaConf.is_missing(node._get_parent(), rest[-1]) if rest else False:
        return NO_DEFAULT
    if OmegaConf.is_config(node):
        return OmegaConf.to_container(node, resolve=False, enum_to_str=True)
    return node._value()


def _same(a: Any, b: Any) -> bool:
    if OmegaConf.is_config(b):
        b = OmegaConf.to_container(b, resolve=False, enum_to_str=True)
    b = getattr(b, "value", b)
    return type(a) is not bool and type(b) is not bool and a == b or a is b


def _restated(compose_cfg: Callable[..., DictConfig]) -> list[str]:
    found = []
    for path in _files():
        raw = OmegaConf.to_container(OmegaConf.load(path), resolve=False)
        overrides, package = _selection(path)
        cfg, inherited = compose_cfg(*overrides), _inherited(path)
        for key, value in _leaves(raw):
            full = f"{package}.{key}" if package else key
            if full.split(".")[0] in NOT_OURS:
                continue
            default = inherited.get(key, NO_DEFAULT)
            if default is NO_DEFAULT:
                default = _schema_default(cfg, full)
            if default is not NO_DEFAULT and _same(value, default):
                found.append(f"{path.relative_to(CONF_DIR)}: {key}: {value!r} is the default")
    return found


@pytest.mark.e2e  # composes every option of every group
def test_no_yaml_restates_a_schema_default(compose_cfg):
    assert _restated(compose_cfg) == []


def _group_wide() -> list[str]:
    by_group: dict[Path, list[dict[str, Any]]] = {}
    for path in _files():
        if path.parent != CONF_DIR and path.read_text().find("@package _global_") < 0:
            raw = OmegaConf.to_container(OmegaConf.load(path), resolve=False)
            by_group.setdefault(path.parent, []).append(dict(_leaves(raw)))
    found = []
    for folder, options in by_group.items():
        if len(options) < 2:
            continue
        shared = set.intersection(*(set(o) for o in options))
        for key in sorted(shared):
            values = [o[key] for o in options]
            if all(v == values[0] for v in values):
                found.append(f"{folder.relative_to(CONF_DIR)}/*: {key}: {values[0]!r}")
    return found


def test_no_value_is_set_alike_in_every_option_of_a_group():
    assert _group_wide() == []


@pytest.mark.parametrize("key, value", [("policy.chunk", 40), ("policy.ensemble_decay", 0.05),
                                        ("preprocess.command_lead", 0.0166667)])
def test_the_values_that_ran_are_the_schema_defaults(compose_cfg, key, value):
    assert OmegaConf.select(compose_cfg(), key) == pytest.approx(value)
