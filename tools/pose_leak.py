"""How much the measured pose reveals contact: the tips' deflection in recorded episodes.

A compliant arm (or the floating rig's soft weld) lags its command when a tip presses on
something, so ``command - measured`` (the 960 Hz ``command`` and ``proprio`` streams) tells
a proprio-only policy that it touches, without touch. For each folder of episodes this
prints, per tip sample: the median deflection (mm) without contact and in contact (the tip's
``taxel_depth_<side>`` at the nearest tactile frame > 0), and the AUC of the deflection as
a contact detector (0.5: it tells nothing; 1: it separates them perfectly).

    python tools/pose_leak.py <data.root>/demos/<key> [...] [--json out.json]
    python tools/pose_leak.py --sweep <multirun dir> [--figure out.png]

``--sweep`` reads a multirun's jobs (``results.json`` and the Hydra overrides, as the
report does: each job's stiffness, ``variant``, seed, demos' folder and evaluation) and
plots each variant's success against the arm's stiffness (the mean and range of its
seeds), beside the deflection's AUC there.
"""

from __future__ import annotations

import argparse
import json
from collections import defaultdict
from pathlib import Path

import numpy as np
from scipy.stats import mannwhitneyu

from tactile_lfd.data.episode_io import EpisodeFile
from tactile_lfd.report.jobs import find_jobs
from tactile_lfd.sim.scene import SIDES


def auc(negative: np.ndarray, positive: np.ndarray) -> float:
    """Probability that a positive's score beats a negative's (ties half): Mann-Whitney U."""
    if not len(negative) or not len(positive):
        return float("nan")
    return float(mannwhitneyu(positive, negative).statistic / (len(positive) * len(negative)))


def episode_deflection(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """``(N, 2)`` deflection (mm) of both tips at every 960 Hz sample, and their contact.

    Args:
        path: An episode file with ``command``, ``proprio`` and ``taxel_depth_<side>``.
    """
    with EpisodeFile(path) as episode:
        t_pose, measured = episode.time("proprio"), episode.read("proprio")
        t_command = episode.time("command")
        at = np.minimum(np.searchsorted(t_command, t_pose), len(t_command) - 1)
        command = episode.read("command")[at]
        contact = []
        for side in SIDES:
            t_frames = episode.time(f"taxel_depth_{side}")
            frame = np.clip(np.searchsorted(t_frames, t_pose), 0, len(t_frames) - 1)
            contact.append(episode.read(f"taxel_depth_{side}")[frame].max(axis=1) > 0)
    diff = (command - measured).reshape(-1, 2, 6)[..., :3]
    deflection = np.round(1e3 * np.linalg.norm(diff, axis=2), 6)  # to the nm: ties are ties
    return deflection, np.stack(contact, axis=1)


def folder_leak(folder: Path) -> dict[str, float]:
    """Deflection without and in contact, and its AUC, over every episode in ``folder``."""
    paths = sorted(folder.glob("*.h5"))
    if not paths:
        raise FileNotFoundError(f"{folder}: no episode files (*.h5)")
    pairs = [episode_deflection(p) for p in paths]
    deflection = np.concatenate([d.ravel() for d, _ in pairs])
    contact = np.concatenate([c.ravel() for _, c in pairs])
    free, touching = deflection[~contact], deflection[contact]
    return {
        "episodes": len(paths),
        "free_mm": float(np.median(free)) if len(free) else float("nan"),
        "contact_mm": float(np.median(touching)) if len(touching) else float("nan"),
        "contact_share": float(contact.mean()),
        "auc": auc(free, touching),
    }


def sweep_jobs(folder: Path) -> list[dict]:
    """Each job of a multirun: its stiffness, variant, seed, demos folder and success rates."""
    jobs = []
    for job in find_jobs(folder):
        if not job.evaluation:  # still running, or not evaluated
            continue
        overrides = dict(o.split("=", 1) for o in job.overrides if "=" in o)
        jobs.append({
            "stiffness": job.results["config"]["robot"]["arm"]["translational_stiffness"],
            "variant": overrides.get("variant", "proposed"),
            "seed": job.results["config"]["seed"],
            "demos": job.results["collect"]["demos_dir"],
            "success": {p: e["success_rate"] for p, e in job.evaluation.items()},
        })
    return jobs


def pooled(jobs: list[dict]) -> dict[tuple[str, str], dict[float, dict]]:
    """Each (variant, protocol)'s success at each stiffness over its seeds.

    Returns:
        ``{(variant, protocol): {stiffness: {"mean", "min", "max", "seeds"}}}``, rates in
        [0, 1]; ``seeds`` is how many jobs (seeds) the stiffness has.
    """
    rates: dict[tuple[str, str], dict[float, list[float]]] = defaultdict(lambda: defaultdict(list))
    for job in jobs:
        for protocol, rate in job["success"].items():
            rates[job["variant"], protocol][job["stiffness"]].append(rate)
    return {
        key: {k: {"mean": float(np.mean(r)), "min": min(r), "max": max(r), "seeds": len(r)}
              for k, r in sorted(by_k.items())}
        for key, by_k in sorted(rates.items())
    }


def plot_sweep(jobs: list[dict], leaks: dict[float, dict], figure: Path) -> None:
    """Success per variant and protocol against stiffness, beside the deflection's AUC.

    Each point is the seeds' mean, its bar their range.
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax, leak_ax) = plt.subplots(1, 2, figsize=(10, 4))
    for (variant, protocol), by_k in pooled(jobs).items():
        k = np.array(list(by_k))
        mean, low, high = (100 * np.array([v[s] for v in by_k.values()])
                           for s in ("mean", "min", "max"))
        seeds = max(v["seeds"] for v in by_k.values())
        ax.errorbar(k, mean, yerr=[mean - low, high - mean], fmt="o-", capsize=3,
                    label=f"{variant}, {protocol} ({seeds} seeds)")
    ax.set(xlabel="translational stiffness (N/m)", ylabel="success (%, seeds' mean and range)",
           ylim=(-5, 105), title="closed-loop success")
    ax.legend(fontsize=8)
    k = sorted(leaks)
    leak_ax.plot(k, [leaks[s]["auc"] for s in k], "s-", color="k")
    leak_ax.set(xlabel="translational stiffness (N/m)", ylim=(0.4, 1.02),
                ylabel="AUC of |command - measured| for contact",
                title="how much the measured pose reveals contact (demos)")
    fig.tight_layout()
    figure.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(figure, dpi=110)


def main() -> None:
    """The command line (the module docstring)."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("folders", nargs="*", type=Path, help="folders of episode files")
    parser.add_argument("--sweep", type=Path, help="a multirun directory")
    parser.add_argument("--figure", type=Path, help="where --sweep saves its figure")
    parser.add_argument("--json", type=Path, help="write the figures there too")
    args = parser.parse_args()
    out: dict = {}
    if args.sweep:
        jobs = sweep_jobs(args.sweep)
        demos = {job["stiffness"]: job["demos"] for job in jobs}  # one folder per stiffness
        leaks = {k: folder_leak(Path(folder)) for k, folder in demos.items()}
        out = {"jobs": jobs, "leak": {str(k): v for k, v in leaks.items()}}
        print("| stiffness (N/m) | deflection free (mm) | in contact (mm) | AUC |")
        print("|---:|---:|---:|---:|")
        for k in sorted(leaks):
            v = leaks[k]
            print(f"| {k:g} | {v['free_mm']:.2f} | {v['contact_mm']:.2f} | {v['auc']:.3f} |")
        protocols = list(jobs[0]["success"])
        print("\n| variant | stiffness (N/m) | seed | " + " | ".join(protocols) + " |")
        print("|---|---:|---:|" + "---:|" * len(protocols))
        for job in sorted(jobs, key=lambda j: (j["variant"], j["stiffness"], j["seed"])):
            rates = " | ".join(f"{100 * job['success'][p]:.0f} %" for p in protocols)
            print(f"| {job['variant']} | {job['stiffness']:g} | {job['seed']} | {rates} |")
        if args.figure:
            plot_sweep(jobs, leaks, args.figure)
    for folder in args.folders:
        out[str(folder)] = leak = folder_leak(folder)
        print(f"{folder}: {leak}")
    if args.json:
        args.json.write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
