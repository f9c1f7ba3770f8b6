"""The report's figures as PNG bytes (matplotlib, no global pyplot state)."""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from tactile_lfd.report.jobs import Job


def _png(figure: Figure) -> bytes:
    FigureCanvasAgg(figure)
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=100, bbox_inches="tight")
    return buffer.getvalue()


def success_rate_chart(jobs: Sequence[Job], protocols: Sequence[str]) -> bytes:
    """Grouped bars: success rate per protocol, one bar per job, Wilson 95 % error bars."""
    figure = Figure(figsize=(max(5.0, 1.6 * len(protocols) + 0.3 * len(jobs)), 3.6))
    axes = figure.add_subplot()
    width = 0.8 / len(jobs)
    x = np.arange(len(protocols))
    for j, job in enumerate(jobs):
        entries = [job.evaluation.get(p) for p in protocols]
        rates = np.array([e["success_rate"] if e else np.nan for e in entries], dtype=float)
        low = np.array([e["ci95"][0] if e else np.nan for e in entries], dtype=float)
        high = np.array([e["ci95"][1] if e else np.nan for e in entries], dtype=float)
        axes.bar(x + (j - (len(jobs) - 1) / 2) * width, rates, width,
                 yerr=np.stack([rates - low, high - rates]), capsize=3,
                 label=job.label if job.agent in (None, "policy") else
                 f"{job.label} [{job.agent_label}]", hatch="//" if job.seed_independent else None)
    axes.set_xticks(x, protocols)
    axes.set_ylim(0, 1.05)
    axes.set_ylabel("success rate (95 % Wilson CI)")
    if len(jobs) > 1:
        axes.legend(fontsize="small", loc="upper left", bbox_to_anchor=(1.0, 1.0))
    return _png(figure)


def read_metrics(path: Path) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """The ``*loss*`` columns of a Lightning ``metrics.csv``: name -> (steps, values)."""
    with path.open(newline="") as f:
        rows = list(csv.DictReader(f))
    columns = [c for c in (rows[0] if rows else {}) if "loss" in c]
    curves = {}
    for column in columns:
        points = [(float(r.get("step") or i), float(r[column]))
                  for i, r in enumerate(rows) if r.get(column) not in (None, "")]
        points = [(s, v) for s, v in points if math.isfinite(v)]
        if points:
            steps, values = map(np.array, zip(*points, strict=True))
            curves[column] = (steps, values)
    return curves


def loss_curves(path: Path, title: str) -> bytes | None:
    """The loss curves of one ``metrics.csv`` (``None`` if it has no loss column)."""
    curves = read_metrics(path)
    if not curves:
        return None
    figure = Figure(figsize=(5.5, 3.2))
    axes = figure.add_subplot()
    for name, (steps, values) in curves.items():
        axes.plot(steps, values, marker="o" if len(steps) < 30 else None, ms=3, label=name)
    if all(np.all(v > 0) for _, v in curves.values()):
        axes.set_yscale("log")
    axes.set_xlabel("step")
    axes.set_ylabel("loss")
    axes.set_title(title, fontsize="small")
    axes.legend(fontsize="small")
    return _png(figure)


ORACLE_PHASES = ("approach", "press", "roll_and_lift", "hold", "regrasp")
"""The expert shadow's phase groups, in episode order (:mod:`tactile_lfd.evaluation.oracle`)."""


def oracle_chart(jobs: Sequence[Job], protocols: Sequence[str]) -> bytes | None:
    """Bars per phase: median distance (mm) of a shadowed job's commands from the expert's.

    One panel per protocol, one bar per job; ``None`` if no job ran with ``eval.oracle``.
    """
    shadowed = [(j, p) for p in protocols for j in jobs
                if "oracle" in (j.evaluation.get(p) or {})]
    if not shadowed:
        return None
    panels = list(dict.fromkeys(p for _, p in shadowed))
    figure = Figure(figsize=(4.2 * len(panels), 3.4))
    for k, protocol in enumerate(panels):
        axes = figure.add_subplot(1, len(panels), k + 1)
        group = [j for j, p in shadowed if p == protocol]
        width = 0.8 / len(group)
        x = np.arange(len(ORACLE_PHASES))
        for i, job in enumerate(group):
            phases = job.evaluation[protocol]["oracle"]["phases"]
            values = [phases.get(name, {}).get("position_mm", np.nan) for name in ORACLE_PHASES]
            axes.bar(x + (i - (len(group) - 1) / 2) * width, values, width, label=job.label)
        axes.set_xticks(x, [name.replace("_", "\n") for name in ORACLE_PHASES], fontsize="small")
        axes.set_title(protocol)
        axes.set_ylabel("median |command - expert's| (mm)")
    if len({j.label for j, _ in shadowed}) > 1:
        figure.axes[-1].legend(fontsize="small", loc="upper left", bbox_to_anchor=(1.0, 1.0))
    return _png(figure)
