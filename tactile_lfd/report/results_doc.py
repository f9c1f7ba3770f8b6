"""``docs/RESULTS.md`` from the comparison study's sweep directory, beside the paper's figures.

``python -m tactile_lfd.report.results_doc SWEEP_DIR [--out docs/RESULTS.md] [--notes F]
[--command "..."] [--saliency-run RUN_DIR]``
reads every job of ``python run.py -m experiment=comparison`` (their ``results.json`` and
overrides), pools each variant's seeds (successes over all its episodes, with a Wilson 95 %
interval, and the mean +- std of the per-seed rates), lists the blind floor
(``variant=replay``/``mean_replay``: the demos' commands played open loop, one evaluation
whatever the seed) below the networks with the learned variants that do not clear it, and
writes the Markdown page with its figures (``docs/images/results_*.png``): success rates
per variant and protocol, the data-efficiency curve and the saliency figure of a
proposed-network job. ``--notes`` appends
a hand-written Markdown file (what was learned); every number on the page comes from the
sweep.
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from tactile_lfd.report.figures import rate_axes, rate_bars
from tactile_lfd.report.jobs import Job, find_jobs
from tactile_lfd.report.pooling import Pooled, distinct, mean_std, pool

VARIANTS = ("proposed", "flatten", "frozen_tactile", "proprio_only")
"""The comparison's networks, in the table's order."""
PAPER = {
    "proposed": {"initial_pose": "95%", "unseen_objects": "95%", "bc.test_loss": "0.04"},
    "frozen_tactile": {"initial_pose": "fails", "unseen_objects": "-", "bc.test_loss": "0.5"},
    "proprio_only": {"initial_pose": "fails", "unseen_objects": "-", "bc.test_loss": "1"},
}
"""The paper's figures (section IV-F): real robot, 5 demonstrations."""
PROTOCOLS = ("initial_pose", "unseen_objects", "pushes", "regrasp")
FLOORS = ("replay", "mean_replay")
"""The blind floor's agents (``eval.agent``): every learned variant must clear them."""


def variant_of(job: Job) -> str:
    """The job's ``variant=`` override (``proposed`` without one)."""
    for override in job.overrides:
        if override.startswith("variant="):
            return override.split("=", 1)[1]
    return "proposed"


def scalars(jobs: Sequence[Job], section: str, key: str) -> list[float]:
    """The jobs' numeric ``results[section][key]`` values."""
    found = ((job.results.get(section) or {}).get(key) for job in jobs)
    return [float(v) for v in found if isinstance(v, int | float)]


def by_variant(jobs: Sequence[Job]) -> dict[str, list[Job]]:
    """The jobs grouped by variant, in the study's order (then any others)."""
    groups: dict[str, list[Job]] = {}
    for job in jobs:
        groups.setdefault(variant_of(job), []).append(job)
    order = [v for v in VARIANTS if v in groups] + sorted(set(groups) - set(VARIANTS))
    return {v: groups[v] for v in order}


def floor_groups(groups: dict[str, list[Job]]) -> dict[str, list[Job]]:
    """The variants whose every job is a blind floor agent (:data:`FLOORS`), in its order."""
    floors = [v for v, jobs in groups.items() if jobs and all(j.agent in FLOORS for j in jobs)]
    floors.sort(key=lambda v: FLOORS.index(groups[v][0].agent))
    return {v: groups[v] for v in floors}


def comparison_table(groups: dict[str, list[Job]]) -> str:
    """Markdown: per variant, pooled success per protocol and BC test loss, with the paper's.

    The networks (:data:`VARIANTS`) first, then the blind floor's rows (``seeds``: distinct
    evaluations, :func:`~tactile_lfd.report.pooling.distinct`).
    """
    lines = ["| variant | seeds | " + " | ".join(PROTOCOLS) + " | BC test loss | paper |",
             "|---|---:|" + "---|" * len(PROTOCOLS) + "---:|---|"]
    floors = floor_groups(groups)
    rows = [(v, v) for v in VARIANTS if v in groups] + [(v, f"{v} (blind floor)") for v in floors]
    for variant, label in rows:
        jobs = groups[variant]
        cells = [(p.cell() if (p := pool(jobs, protocol)) else "-") for protocol in PROTOCOLS]
        paper = PAPER.get(variant)
        paper_text = (", ".join(f"{k} {v}" for k, v in paper.items()) if paper
                      else "not reported")
        lines.append(f"| {label} | {len(distinct(jobs))} | " + " | ".join(cells)
                     + f" | {mean_std(scalars(jobs, 'bc', 'test_loss_next'))} | {paper_text} |")
    return "\n".join(lines)


def floor_summary(groups: dict[str, list[Job]]) -> str:
    """Markdown bullets: per protocol, the best blind floor and the learned variants not above it.

    Empty without floor jobs. A learned variant is any group that is not a floor.
    """
    floors = floor_groups(groups)
    learned = {v: jobs for v, jobs in groups.items() if v not in floors}
    lines = []
    for protocol in PROTOCOLS:
        pooled = {v: p for v, jobs in floors.items() if (p := pool(jobs, protocol))}
        if not pooled:
            continue
        best = max(pooled, key=lambda v: pooled[v].rate)
        below = [f"{v} {p.rate:.0%}" for v, jobs in learned.items()
                 if (p := pool(jobs, protocol)) and p.rate <= pooled[best].rate]
        lines.append(f"- {protocol}: floor {pooled[best].rate:.0%} ({best}); not above it: "
                     + (", ".join(below) or "none"))
    return "\n".join(lines)


def efficiency_points(groups: dict[str, list[Job]], protocol: str) -> list[tuple[int, Pooled]]:
    """(number of training demos, pooled result) for the proposed network's variants."""
    points = []
    for variant, jobs in groups.items():
        if variant != "proposed" and not re.fullmatch(r"demos_\d+", variant):
            continue
        demos = {len((job.results.get("bc") or {}).get("demos") or []) for job in jobs}
        pooled = pool(jobs, protocol)
        if pooled and len(demos) == 1 and (n := demos.pop()) > 0:
            points.append((n, pooled))
    return sorted(points, key=lambda point: point[0])


def efficiency_table(points: Sequence[tuple[int, Pooled]], protocol: str) -> str:
    """Markdown: success on ``protocol`` per number of training demonstrations."""
    lines = [f"| training demos | {protocol} |", "|---:|---|"]
    lines += [f"| {n} | {pooled.cell()} |" for n, pooled in points]
    return "\n".join(lines)


def _save(figure: Figure, path: Path) -> None:
    FigureCanvasAgg(figure)
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=110, bbox_inches="tight")


def comparison_plot(groups: dict[str, list[Job]]) -> Figure:
    """Grouped bars: pooled success per protocol, one bar per variant, Wilson error bars.

    Each bar states its pooled episodes (``n=``); the paper's 95 % is the dashed line.
    """
    floors = floor_groups(groups)
    variants = [v for v in VARIANTS if v in groups] + list(floors)
    figure = Figure(figsize=(7.5, 3.8))
    axes = figure.add_subplot()
    rate_axes(axes, PROTOCOLS, "success (seeds pooled, 95 % CI)")
    width = 0.8 / max(1, len(variants))
    for i, variant in enumerate(variants):
        pooled = [pool(groups[variant], p) for p in PROTOCOLS]
        rates = [(p.rate, *p.ci95, p.episodes) if p else None for p in pooled]
        x = np.arange(len(PROTOCOLS)) + (i - (len(variants) - 1) / 2) * width
        rate_bars(axes, x, rates, width,
                  label=f"{variant} (floor)" if variant in floors else variant,
                  hatch="//" if variant in floors else None)
    axes.legend(fontsize="small", loc="upper left", bbox_to_anchor=(1.0, 1.0))
    return figure


def comparison_figure(groups: dict[str, list[Job]], path: Path) -> None:
    """Write :func:`comparison_plot` to ``path`` (PNG)."""
    _save(comparison_plot(groups), path)


def efficiency_figure(points: Sequence[tuple[int, Pooled]], protocol: str, path: Path) -> None:
    """Success on ``protocol`` against training demonstrations (log x), Wilson error bars."""
    figure = Figure(figsize=(4.5, 3.2))
    axes = figure.add_subplot()
    demos = np.array([n for n, _ in points], dtype=float)
    rates = np.array([p.rate for _, p in points])
    low = np.array([p.ci95[0] for _, p in points])
    high = np.array([p.ci95[1] for _, p in points])
    axes.errorbar(demos, rates, yerr=np.stack([rates - low, high - rates]), marker="o",
                  capsize=3)
    axes.set_xscale("log")
    axes.set_xticks(demos, [str(int(n)) for n in demos])
    axes.set_ylim(-0.02, 1.05)
    axes.set_xlabel("training demonstrations")
    axes.set_ylabel(f"{protocol} success")
    _save(figure, path)


def saliency_png(groups: dict[str, list[Job]], extra: Path | None = None) -> Path | None:
    """A saliency figure of a proposed-network job (else of the ``extra`` run).

    The figure of a successful rollout when there is one (``results.json``'s
    ``saliency.episodes``), else the first.
    """
    folders = [job.path for job in groups.get("proposed", [])] + ([extra] if extra else [])
    found: list[Path] = []
    for folder in map(Path, folders):
        results = folder / "results.json"
        saliency = json.loads(results.read_text()).get("saliency") if results.is_file() else None
        for episode in (saliency or {}).get("episodes", []):
            if episode.get("outcome") == "success":
                return folder / episode["figure"]
        found += sorted(folder.glob("saliency/*.png"))
    return found[0] if found else None


def write_results(sweep_dir: str | Path, out: str | Path, notes: str | Path | None = None,
                  command: str = "python run.py -m experiment=comparison",
                  saliency_run: str | Path | None = None) -> Path:
    """Write the results page (module docstring); returns its path.

    Args:
        sweep_dir: The comparison's sweep directory.
        out: The Markdown file to write; figures go to ``images/`` beside it.
        notes: A Markdown file appended to the page.
        command: The command the sweep ran, as the page quotes it.
        saliency_run: A run directory whose ``saliency/`` figure to show when no job of
            the sweep has one (e.g. a proposed-network run of ``stage=saliency``).

    Raises:
        FileNotFoundError: If ``sweep_dir`` holds no job.
    """
    out = Path(out)
    images = out.parent / "images"
    jobs = find_jobs(sweep_dir)
    groups = by_variant(jobs)
    points = efficiency_points(groups, "initial_pose")
    comparison_figure(groups, images / "results_comparison.png")
    parts: list[str] = [
        "# Results: the comparison study in simulation\n",
        "Generated by `python -m tactile_lfd.report.results_doc` from the sweep "
        f"of `{command}` ({len(jobs)} jobs). Rates pool each variant's seeds: successes over "
        "all its episodes with a Wilson 95 % interval, then the range of the per-seed rates. "
        "BC test loss: the loss of the next command on the held-out test demonstration "
        "(`bc.test_loss_next`, mean +- std over seeds), in the targets' normalised units. "
        "Evaluation seeds (`eval.seed=0`) were never used for tuning.\n",
        "## Success rates and BC test losses\n",
        comparison_table(groups) + "\n",
    ]
    if floor_summary(groups):
        parts += ["The blind floor: the training demonstrations' commands played open loop "
                  "(`eval.agent=replay`: episode i plays demo i mod 5; `mean_replay`: their "
                  "mean trajectory), one evaluation whatever the seed. Every learned variant "
                  "must clear it.\n", floor_summary(groups) + "\n"]
    parts.append("![success rates per variant](images/results_comparison.png)\n")
    cae = {k: scalars(jobs, "cae", k) for k in ("val_mse", "val_ssim")}
    if cae["val_mse"]:
        parts.append(f"CAE (shared by every job): val MSE {mean_std(cae['val_mse'])}, SSIM "
                     f"{mean_std(cae['val_ssim'])}; the paper: MSE 0.015, SSIM 0.934.\n")
    if len(points) > 1:
        efficiency_figure(points, "initial_pose", images / "results_data_efficiency.png")
        parts += ["## Data efficiency (proposed network)\n",
                  efficiency_table(points, "initial_pose") + "\n",
                  "![data efficiency](images/results_data_efficiency.png)\n"]
    saliency = saliency_png(groups, Path(saliency_run) if saliency_run else None)
    if saliency is not None:
        shutil.copyfile(saliency, images / "results_saliency.png")
        parts += ["## Saliency: touch vs proprioception over a grasp\n",
                  f"From `{saliency}`.\n", "![saliency](images/results_saliency.png)\n"]
    if notes is not None:
        parts.append(Path(notes).read_text())
    out.write_text("\n".join(parts))
    return out


def main(argv: Sequence[str] | None = None) -> Any:
    """The command line (module docstring)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sweep_dir")
    parser.add_argument("--out", default="docs/RESULTS.md")
    parser.add_argument("--notes", default=None)
    parser.add_argument("--command", default="python run.py -m experiment=comparison")
    parser.add_argument("--saliency-run", default=None)
    args = parser.parse_args(argv)
    print(write_results(args.sweep_dir, args.out, args.notes, args.command, args.saliency_run))


if __name__ == "__main__":
    main()
