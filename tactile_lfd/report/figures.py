"""The report's figures as PNG bytes (matplotlib, no global pyplot state)."""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from tactile_lfd.report.jobs import Job


def _png(figure: Figure) -> bytes:
    FigureCanvasAgg(figure)
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=100, bbox_inches="tight")
    return buffer.getvalue()


PAPER_RATE = 0.95
"""The paper's success rate of the proposed network (real rig, initial poses and unseen
objects, section IV-F): the dashed line of every success-rate chart."""
PAPER_LABEL = "paper (real rig): 95 %"

Rate = tuple[float, float, float, int]
"""One bar: success rate, its 95 % interval's low and high ends, and its episodes ``n``."""


def rate_axes(axes: Axes, protocols: Sequence[str], ylabel: str) -> None:
    """Lay out a success-rate chart: a tick per protocol, 0 to 1, the paper's rate dashed.

    The tick labels sit low enough for the ``n=`` of :func:`rate_bars` above them.
    """
    axes.set_xticks(np.arange(len(protocols)), protocols)
    axes.tick_params(axis="x", pad=28, length=0)
    axes.set_ylim(0, 1.05)
    axes.set_ylabel(ylabel)
    axes.axhline(PAPER_RATE, color="0.25", linestyle="--", linewidth=1, zorder=0.5)
    axes.text(0.99, PAPER_RATE + 0.01, PAPER_LABEL, transform=axes.get_yaxis_transform(),
              ha="right", va="bottom", fontsize="small", color="0.25")


def rate_bars(axes: Axes, x: np.ndarray, rates: Sequence[Rate | None], width: float,
              **style: Any) -> None:
    """Bars at ``x`` with their 95 % error bars, and ``n=<episodes>`` under each bar.

    Args:
        axes: The chart (laid out by :func:`rate_axes`).
        x: The bars' centres.
        rates: Per bar, :data:`Rate` (``None``: no bar).
        width: The bars' width.
        **style: More arguments of ``Axes.bar`` (``label``, ``hatch``).
    """
    rate, low, high = (np.array([r[k] if r else np.nan for r in rates], dtype=float)
                       for k in range(3))
    axes.bar(x, rate, width, yerr=np.stack([rate - low, high - rate]), capsize=3, **style)
    for centre, r in zip(x, rates, strict=True):
        if r:
            axes.text(centre, -0.015, f"n={r[3]}", transform=axes.get_xaxis_transform(),
                      rotation=90, ha="center", va="top", fontsize=7)


def success_rate_figure(jobs: Sequence[Job], protocols: Sequence[str]) -> Figure:
    """Grouped bars: success rate per protocol, one bar per job, Wilson 95 % error bars.

    Each bar states its episodes (``n=``); the paper's 95 % is the dashed line.
    """
    figure = Figure(figsize=(max(5.0, 1.6 * len(protocols) + 0.3 * len(jobs)), 3.8))
    axes = figure.add_subplot()
    rate_axes(axes, protocols, "success rate (95 % Wilson CI)")
    width = 0.8 / len(jobs)
    x = np.arange(len(protocols))
    for j, job in enumerate(jobs):
        entries = [job.evaluation.get(p) for p in protocols]
        rates = [(e["success_rate"], *e["ci95"], e["episodes"]) if e else None for e in entries]
        rate_bars(axes, x + (j - (len(jobs) - 1) / 2) * width, rates, width,
                  label=job.label if job.agent in (None, "policy") else
                  f"{job.label} [{job.agent_label}]",
                  hatch="//" if job.seed_independent else None)
    if len(jobs) > 1:
        axes.legend(fontsize="small", loc="upper left", bbox_to_anchor=(1.0, 1.0))
    return figure


def success_rate_chart(jobs: Sequence[Job], protocols: Sequence[str]) -> bytes:
    """:func:`success_rate_figure` as PNG bytes."""
    return _png(success_rate_figure(jobs, protocols))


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
