"""The jobs of a run or multirun directory, as the report reads them.

A job is a directory with a ``results.json`` (``tactile_lfd.study.pipeline.run_stages``) and,
for Hydra jobs, ``.hydra/overrides.yaml``. ``DIR`` is one job (a run directory) or holds
jobs below it (a multirun sweep directory: ``0/``, ``1/``, ...).
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

REPORT_FILES = "report_files"
"""The report's own folder (its figures), skipped when looking for a job's images."""
MAX_IMAGES = 24
"""Images of one job shown in the report, at most (the first, by path)."""
MAX_IMAGE_BYTES = 4 * 2**20
AGENT_ROLES = {"policy": "learned", "expert": "ceiling", "replay": "blind floor",
               "mean_replay": "blind floor"}
"""What each ``eval.agent`` is to the study (:class:`~tactile_lfd.evaluation.schema.AgentKind`)."""


@dataclass
class Job:
    """One job's outputs.

    Attributes:
        name: Its path relative to the report's directory (its own name for a single run).
        path: Its directory.
        overrides: Its Hydra overrides (``[]`` without ``.hydra/overrides.yaml``).
        results: Its ``results.json``.
        metrics: Its CSV loggers' ``metrics.csv`` files.
        images: Its PNG figures (CAE reconstructions, tactile frames, saliency, ...).
        videos: Its ``.mp4`` files.
    """

    name: str
    path: Path
    overrides: list[str]
    results: dict[str, Any]
    metrics: list[Path] = field(default_factory=list)
    images: list[Path] = field(default_factory=list)
    videos: list[Path] = field(default_factory=list)

    @property
    def label(self) -> str:
        """A short name: the overrides, else the directory's name."""
        return " ".join(self.overrides) or self.path.resolve().name

    @property
    def evaluation(self) -> dict[str, dict[str, Any]]:
        """``results.json``'s ``eval`` entries by protocol (``evaluate``: the stage's key)."""
        return self.results.get("eval") or self.results.get("evaluate") or {}

    @property
    def agent(self) -> str | None:
        """Who drove its evaluation: ``eval.agent``, or ``None`` if unknown.

        ``policy``, ``expert``, ``replay`` or ``mean_replay``, from its ``eval`` entries or
        its config.
        """
        for entry in self.evaluation.values():
            if isinstance(entry, dict) and entry.get("agent"):
                return str(entry["agent"])
        agent = ((self.results.get("config") or {}).get("eval") or {}).get("agent")
        return None if agent is None else str(agent)

    @property
    def agent_label(self) -> str:
        """``"replay (blind floor)"``, ``"policy (learned)"``; ``"-"`` if unknown.

        A policy corrected by the ``dagger`` stage says so, with the expert labels it used.
        """
        if self.agent is None:
            return "-"
        labels = (self.results.get("dagger") or {}).get("labels")
        if self.agent == "policy" and labels:
            return f"policy (learned + DAgger, {labels} expert labels)"
        role = AGENT_ROLES.get(self.agent)
        return f"{self.agent} ({role})" if role else self.agent

    @property
    def seed_independent(self) -> bool:
        """Whether its evaluation ignores ``seed`` (which seeds BC): any agent but the policy.

        Jobs of such an agent that differ only in ``seed`` evaluated the same episodes with
        the same agent (one cached artifact): they count once when seeds are pooled.
        """
        return self.agent not in (None, "policy")


def _natural_key(path: Path) -> list[Any]:
    """Sort ``10`` after ``9``."""
    return [int(part) if part.isdigit() else part for part in re.split(r"(\d+)", str(path))]


def _files(root: Path, pattern: str) -> list[Path]:
    found = (p for p in root.rglob(pattern) if REPORT_FILES not in p.relative_to(root).parts)
    return sorted(found, key=_natural_key)


def _read(path: Path, parse: Any, expected: type) -> Any:
    """``parse(text)`` of the file ``path``, which must be a ``expected`` (a list or a dict).

    Raises:
        ValueError: Naming the file if it cannot be read or parsed, or holds something else.
    """
    try:
        value = parse(path.read_text())
    except (OSError, ValueError, yaml.YAMLError) as error:  # JSON errors are ValueErrors
        raise ValueError(f"{path} cannot be read: {error}") from None
    if not isinstance(value, expected):
        raise ValueError(f"{path} holds a {type(value).__name__}, not a "
                         f"{'mapping' if expected is dict else expected.__name__}")
    return value


def read_job(path: Path, root: Path) -> Job:
    """Read the job in ``path`` (``root``: the report's directory).

    Raises:
        ValueError: If its ``results.json`` or ``.hydra/overrides.yaml`` cannot be read, or
            is not a mapping and a list (naming the file).
    """
    overrides_file = path / ".hydra" / "overrides.yaml"
    overrides = (_read(overrides_file, lambda text: yaml.safe_load(text) or [], list)
                 if overrides_file.is_file() else [])
    images = [p for p in _files(path, "*.png") if p.stat().st_size <= MAX_IMAGE_BYTES]
    return Job(
        name=str(path.relative_to(root)) if path != root else path.resolve().name,
        path=path,
        overrides=[str(o) for o in overrides],
        results=_read(path / "results.json", json.loads, dict),
        metrics=_files(path, "metrics.csv"),
        images=images[:MAX_IMAGES],
        videos=_files(path, "*.mp4"),
    )


def find_jobs(root: str | Path) -> list[Job]:
    """Every job in ``root``: itself if it has a ``results.json``, else those below it.

    Raises:
        FileNotFoundError: If there is no ``results.json`` in or below ``root``.
    """
    root = Path(root)
    if (root / "results.json").is_file():
        return [read_job(root, root)]
    dirs = sorted({p.parent for p in root.rglob("results.json")}, key=_natural_key)
    dirs = [d for d in dirs if not any(parent in dirs for parent in d.parents)]
    if not dirs:
        raise FileNotFoundError(f"no results.json in or below {root}")
    return [read_job(d, root) for d in dirs]
