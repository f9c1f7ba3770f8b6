"""Run every benchmark one after another and write ``docs/BENCHMARKS.md``.

``python benchmarks/run_all.py [name ...]`` runs ``benchmarks/bench_<name>.py`` (all of
them by default) in turn, so no two compete for the two cores, and collects the Markdown
table each prints into ``docs/BENCHMARKS.md``, with the command that reproduces it and the
machine's load while it ran. Each benchmark also writes ``benchmarks/results/<name>.json``.
"""

from __future__ import annotations

import os
import platform
import shutil
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
DOC = HERE.parent / "docs" / "BENCHMARKS.md"
RESULTS = HERE / "results"
TITLES = {
    "tactile": "TacTip sensor model (issue 2)",
    "sim": "Simulated task (issue 2)",
    "data": "Preprocessing and episode files (issue 3)",
    "collect": "Collecting the default dataset (issue 3)",
    "storage": "Storing tactile frames: pixels or taxel states (issue 18)",
    "models": "CAE and BC training (issue 4)",
    "eval": "Closed-loop evaluation (issue 5)",
    "policy": "The policy's step at 64 and 256 px, one core (issue 18)",
    "gpu": "`experiment=paper` on a GPU (issue 18)",
    "pipeline": "The whole run, `python run.py` (issue 5)",
    "mujoco": "MuJoCo 4.0.1 against 4.1.0: the env step and the whole run (issue 11)",
}
ARGS = {"mujoco": ["--run"]}
"""Arguments a benchmark runs with here (none for the others)."""
NEEDS_GPU = ("gpu",)
"""Benchmarks run only where ``nvidia-smi`` is found; elsewhere their section stays as is."""


def run(name: str) -> str:
    """Run one benchmark; its Markdown section (also kept in ``results/<name>.section.md``)."""
    command = [sys.executable, str(HERE / f"bench_{name}.py"), *ARGS.get(name, [])]
    load_before = os.getloadavg()[0]
    start = time.perf_counter()
    out = subprocess.run(command, capture_output=True, text=True, check=True, cwd=HERE.parent)
    seconds = time.perf_counter() - start
    section = (
        f"## {TITLES.get(name, name)}\n\n"
        f"`{' '.join(['python', f'benchmarks/bench_{name}.py', *ARGS.get(name, [])])}` "
        f"({seconds:.0f} s; 1-min load average "
        f"{load_before:.1f} before, {os.getloadavg()[0]:.1f} after; "
        f"figures in `benchmarks/results/{name}.json`)\n\n{out.stdout.strip()}\n"
    )
    (RESULTS / f"{name}.section.md").write_text(section)
    return section


def assemble() -> None:
    """Write the document from the latest section of every benchmark."""
    sections = [(RESULTS / f"{n}.section.md").read_text() for n in TITLES
                if (RESULTS / f"{n}.section.md").is_file()]
    header = (
        "# Benchmarks\n\n"
        f"Measured on {platform.machine()}, {os.cpu_count()} cores, Python "
        f"{platform.python_version()}, by `python benchmarks/run_all.py` on "
        f"{time.strftime('%Y-%m-%d')}. Medians of repeats; ratios are measured side by side "
        "in one run. Shared machines: the load average shows how quiet it was.\n"
    )
    DOC.write_text("\n".join([header, *sections]))
    print(DOC.read_text())


def main(names: list[str]) -> None:
    """Run the named benchmarks (all by default) and write the document.

    The document holds the latest section of every benchmark, so rerunning one keeps the
    others' figures; by default the :data:`NEEDS_GPU` ones run only on a GPU machine.
    ``--assemble`` only rewrites the document from the sections.
    """
    if names != ["--assemble"]:
        gpu = shutil.which("nvidia-smi") is not None
        for name in names or [n for n in TITLES if (HERE / f"bench_{n}.py").is_file()
                              and (gpu or n not in NEEDS_GPU)]:
            run(name)
    assemble()


if __name__ == "__main__":
    main(sys.argv[1:])
