"""The comparison report of a run or a multirun: ``write_report(dir) -> (html, md)``.

Contents: a table of every job's overrides, agent (the learned ``policy``, the ``expert``
ceiling or a ``replay``/``mean_replay`` blind floor) and results (success rates with Wilson
95 % intervals per protocol; CAE and BC losses), the same pooled over seeds per variant (for
a multirun over ``seed``; a seed-independent agent's jobs count once), the previews'
outcomes and lifts (``stage=preview``), the jobs that failed
and their errors, failure reasons, per-object / per-direction rates, a success-rate bar chart
with error bars, loss curves from the CSV loggers' ``metrics.csv``, the PNG figures found in
each job (CAE reconstructions, tactile frames, saliency maps) and links to its videos.
``report.html`` embeds everything; ``report.md`` links the figures, written to
``report_files/``.
"""

from __future__ import annotations

import os
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from tactile_lfd.evaluation.oracle import TOLERANCE_MM
from tactile_lfd.evaluation.schema import ProtocolName
from tactile_lfd.report.figures import loss_curves, oracle_chart, success_rate_chart
from tactile_lfd.report.jobs import REPORT_FILES, Job, find_jobs
from tactile_lfd.report.pooling import distinct, mean_std, pool
from tactile_lfd.report.render import (
    Block,
    Heading,
    Image,
    Links,
    Table,
    render_html,
    render_markdown,
)

SCALARS = (("cae", "val_mse"), ("cae", "val_ssim"), ("bc", "val_loss"), ("bc", "test_loss"))
"""``results.json`` values shown beside the success rates, when a job has them."""


def format_rate(entry: dict[str, Any] | None) -> str:
    """``"0.95 [0.76, 0.99] (19/20)"``; ``"-"`` without an entry."""
    if not entry or entry.get("success_rate") is None:
        return "-"
    low, high = entry["ci95"]
    rate = entry["success_rate"]
    return f"{rate:.2f} [{low:.2f}, {high:.2f}] ({entry['successes']}/{entry['episodes']})"


def _scalar(job: Job, section: str, key: str) -> str:
    value = (job.results.get(section) or {}).get(key)
    return f"{value:.4g}" if isinstance(value, int | float) else "-"


def protocols_of(jobs: Sequence[Job]) -> list[str]:
    """The protocols any job evaluated, the paper's first, in its order."""
    found = {p for job in jobs for p in job.evaluation}
    known = [p.value for p in ProtocolName]
    return [p for p in known if p in found] + sorted(found - set(known))


def results_table(jobs: Sequence[Job], protocols: Sequence[str]) -> Table:
    """One row per job: overrides, agent (and its role), success rates, losses."""
    scalars = [s for s in SCALARS if any(_scalar(j, *s) != "-" for j in jobs)]
    headers = ["job", "overrides", "agent", *protocols, *(".".join(s) for s in scalars)]
    rows = [
        [job.name, " ".join(job.overrides) or "-", job.agent_label,
         *(format_rate(job.evaluation.get(p)) for p in protocols),
         *(_scalar(job, *s) for s in scalars)]
        for job in jobs
    ]
    return Table(headers, rows)


def failures_table(jobs: Sequence[Job], protocols: Sequence[str]) -> Table:
    """One row per job, protocol and failure reason."""
    rows = [
        [job.name, p, reason, str(count)]
        for job in jobs for p in protocols
        for reason, count in (job.evaluation.get(p) or {}).get("failures", {}).items()
    ]
    return Table(["job", "protocol", "failure", "episodes"], rows)


def groups_table(jobs: Sequence[Job], protocols: Sequence[str]) -> Table:
    """Rates per object (``unseen_objects``) and per push direction (``pushes``)."""
    rows = [
        [job.name, p, group, format_rate(entry)]
        for job in jobs for p in protocols
        for group, entry in (job.evaluation.get(p) or {}).get("groups", {}).items()
    ]
    return Table(["job", "protocol", "object / direction", "success rate"], rows)


def without_seed(job: Job) -> str:
    """A job's overrides without ``seed=``: the variant its seeds repeat."""
    return " ".join(o for o in job.overrides if not o.startswith("seed=")) or "default"


def pooled_table(jobs: Sequence[Job], protocols: Sequence[str]) -> Table:
    """One row per variant (jobs differing only in ``seed``): seeds pooled.

    Each cell: the pooled success rate with its Wilson 95 % interval over all the seeds'
    episodes and the range of the per-seed rates; BC test loss as mean +- std. ``seeds``
    counts distinct evaluations (:func:`~tactile_lfd.report.pooling.distinct`: a blind
    floor's or the expert's jobs are one evaluation whatever their seeds).
    """
    variants: dict[str, list[Job]] = {}
    for job in jobs:
        variants.setdefault(without_seed(job), []).append(job)
    rows = [
        [name, group[0].agent_label, str(len(distinct(group))),
         *((p.cell() if (p := pool(group, protocol)) else "-") for protocol in protocols),
         mean_std([v for j in group
                   if isinstance(v := (j.results.get("bc") or {}).get("test_loss_next"),
                                 int | float)])]
        for name, group in variants.items()
    ]
    return Table(["variant", "agent", "seeds", *protocols, "bc.test_loss_next"], rows)


def oracle_table(jobs: Sequence[Job], protocols: Sequence[str]) -> Table:
    """One row per shadowed job and protocol: how many episodes left the expert, where first."""
    rows = []
    for job in jobs:
        for protocol in protocols:
            oracle = (job.evaluation.get(protocol) or {}).get("oracle")
            if oracle:
                first = ", ".join(f"{k} {v}" for k, v in oracle["first_divergence_phase"].items())
                rows.append([job.label, protocol, f"{oracle['diverged']}/{oracle['episodes']}",
                             first or "-", str(oracle["first_divergence_time"] or "-")])
    return Table(["job", "protocol", f"diverged (> {TOLERANCE_MM:g} mm)", "first in phase",
                  "median time (s)"], rows)


def dagger_table(jobs: Sequence[Job]) -> Table:
    """One row per DAgger round of each job that ran one: its roll-outs, labels, retraining."""
    rows = [
        [job.label, str(r["round"]), f"{r['successes']}/{r['episodes']}", str(r["labels"]),
         str(r["relabelled_episodes"]), str(r["epochs"]), f"{r['val_loss']:.4g}"]
        for job in jobs for r in (job.results.get("dagger") or {}).get("rounds", [])
    ]
    return Table(["job", "round", "roll-outs grasped", "expert labels",
                  "relabelled episodes trained on", "epochs", "bc val_loss"], rows)


def preview_table(jobs: Sequence[Job]) -> Table:
    """One row per job that ran ``stage=preview``: its outcome, the object's highest lift."""
    rows = [
        [job.name, " ".join(job.overrides) or "-", str(preview["outcome"]),
         f"{preview['max_lift_mm']:.1f}", str(preview["steps"])]
        for job in jobs if (preview := job.results.get("preview"))
    ]
    return Table(["job", "overrides", "outcome", "max lift (mm)", "steps"], rows)


def errors_table(jobs: Sequence[Job]) -> Table:
    """One row per failed job: the stage, the error type and message."""
    rows = [
        [job.name, " ".join(job.overrides) or "-", error.get("stage", "-"),
         f"{error.get('type', '')}: {error.get('message', '')}"[:300]]
        for job in jobs if (error := job.results.get("error"))
    ]
    return Table(["job", "overrides", "stage", "error"], rows)


def _relative(path: Path, root: Path) -> str:
    return Path(os.path.relpath(path, root)).as_posix()


def job_blocks(job: Job, root: Path, files: Path) -> list[Block]:
    """A job's loss curves, figures and videos (loss-curve PNGs are written to ``files``)."""
    blocks: list[Block] = []
    for i, csv_path in enumerate(job.metrics):
        title = _relative(csv_path.parent, job.path)
        png = loss_curves(csv_path, f"{job.name}: {title}")
        if png is not None:
            target = files / f"loss_{re.sub(r'[^A-Za-z0-9]+', '_', job.name)}_{i}.png"
            target.write_bytes(png)
            blocks.append(Image(png, _relative(target, root), f"loss curves: {title}"))
    blocks += [Image(p.read_bytes(), _relative(p, root), _relative(p, job.path))
               for p in job.images]
    if job.videos:
        blocks.append(Links([(_relative(v, job.path), _relative(v, root)) for v in job.videos]))
    return [Heading(f"Job {job.name}: {job.label}", 3), *blocks] if blocks else []


def build_blocks(jobs: Sequence[Job], root: Path, files: Path) -> list[Block]:
    """The whole report's blocks (module docstring)."""
    protocols = protocols_of(jobs)
    blocks: list[Block] = [Heading("Results"), results_table(jobs, protocols)]
    if len({without_seed(j) for j in jobs}) < len(jobs) and protocols:
        blocks += [Heading("By variant, seeds pooled"), pooled_table(jobs, protocols)]
    previews = preview_table(jobs)
    if previews.rows:
        blocks += [Heading("Preview: the reference roll-and-lift"), previews]
    errors = errors_table(jobs)
    if errors.rows:
        blocks += [Heading("Failed jobs"), errors]
    if protocols:
        chart = success_rate_chart(jobs, protocols)
        (files / "success_rates.png").write_bytes(chart)
        blocks.append(Image(chart, f"{REPORT_FILES}/success_rates.png", "success rates"))
        for title, table in (("Failures", failures_table(jobs, protocols)),
                             ("By object and push direction", groups_table(jobs, protocols))):
            if table.rows:
                blocks += [Heading(title), table]
        oracle = oracle_chart(jobs, protocols)
        if oracle is not None:
            (files / "oracle.png").write_bytes(oracle)
            blocks += [Heading("Where the agent leaves the expert (eval.oracle)"),
                       Image(oracle, f"{REPORT_FILES}/oracle.png", "expert shadow"),
                       oracle_table(jobs, protocols)]
    dagger = dagger_table(jobs)
    if dagger.rows:
        blocks += [Heading("DAgger rounds (beyond the paper: the expert relabels roll-outs)"),
                   dagger]
    details = [b for job in jobs for b in job_blocks(job, root, files)]
    if details:
        blocks += [Heading("Training curves, figures and videos"), *details]
    return blocks


def write_report(directory: str | Path) -> tuple[Path, Path]:
    """Write ``report.html`` and ``report.md`` into ``directory`` (a run or a multirun).

    Returns:
        The paths of the HTML and the Markdown files.

    Raises:
        FileNotFoundError: If no job (``results.json``) is in or below ``directory``.
    """
    root = Path(directory)
    jobs = find_jobs(root)
    files = root / REPORT_FILES
    files.mkdir(exist_ok=True)
    for old in files.glob("*.png"):
        old.unlink()
    blocks = build_blocks(jobs, root, files)
    title = f"tactile_lfd report: {root.resolve().name} ({len(jobs)} job{'s' * (len(jobs) > 1)})"
    html_path, md_path = root / "report.html", root / "report.md"
    html_path.write_text(render_html(title, blocks))
    md_path.write_text(render_markdown(title, blocks))
    return html_path, md_path


def report_stage(cfg: Any, run_dir: Path) -> dict[str, str]:
    """The pipeline's ``report`` stage: :func:`write_report` of the run directory."""
    html_path, md_path = write_report(run_dir)
    return {"html": str(html_path), "markdown": str(md_path)}
