"""Run every benchmark one after another and update ``docs/BENCHMARKS.md``.

``python benchmarks/run_all.py [name ...]`` runs ``benchmarks/bench_<name>.py`` (all of
them by default) in turn, so no two compete for the two cores, and puts the Markdown table
each prints into ``docs/BENCHMARKS.md``, with the command that reproduces it and the
machine's load while it ran, between the markers ``<!-- run_all:<name> -->`` and
``<!-- /run_all:<name> -->``: a rerun replaces that block only, and the notes written
around it stay. Each benchmark also writes ``benchmarks/results/<name>.json``.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

from tactile_lfd.data.atomic import commit, temp_path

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
    "growth": "How each stage's cost grows with its work (issue 18)",
    "video": "An evaluation video's frame in software GL (issue 18)",
    "mujoco": "MuJoCo 4.0.1 against 4.1.0: the env step and the whole run (issue 11)",
}
HEADER = (
    "# Benchmarks\n\nMeasured on this project's 2-core x86_64 machine (Python 3.11) by "
    "`python benchmarks/run_all.py`, unless a section says otherwise. Medians of repeats; "
    "ratios are measured side by side in one run. Shared machines: the load average shows "
    "how quiet it was.\n"
)
"""The document's opening, when there is no document yet."""
ARGS = {"mujoco": ["--run"]}
"""Arguments a benchmark runs with here (none for the others)."""
NEEDS_GPU = ("gpu",)
"""Benchmarks run only where ``nvidia-smi`` is found; elsewhere their section stays as is."""


def block(name: str, body: str) -> str:
    """``body`` between the markers that let :func:`assemble` replace it in the document."""
    return f"<!-- run_all:{name} -->\n{body.strip()}\n<!-- /run_all:{name} -->"


def run(name: str) -> str:
    """Run one benchmark; its generated block (also kept in ``results/<name>.section.md``)."""
    command = [sys.executable, str(HERE / f"bench_{name}.py"), *ARGS.get(name, [])]
    load_before = os.getloadavg()[0]
    start = time.perf_counter()
    out = subprocess.run(command, capture_output=True, text=True, check=True, cwd=HERE.parent)
    seconds = time.perf_counter() - start
    generated = block(
        name,
        f"`{' '.join(['python', f'benchmarks/bench_{name}.py', *ARGS.get(name, [])])}` "
        f"({seconds:.0f} s, {time.strftime('%Y-%m-%d')}; 1-min load average "
        f"{load_before:.1f} before, {os.getloadavg()[0]:.1f} after; "
        f"figures in `benchmarks/results/{name}.json`)\n\n{out.stdout.strip()}",
    )
    (RESULTS / f"{name}.section.md").write_text(generated + "\n")
    return generated


def assemble(doc: str, blocks: dict[str, str]) -> str:
    """``doc`` with each benchmark's generated block replaced by ``blocks[name]``.

    Only the text between a benchmark's markers (:func:`block`) is replaced; the notes
    written around it stay. A benchmark without a block in ``doc`` gets a new section at
    the end, under its :data:`TITLES` heading.
    """
    for name, generated in blocks.items():
        pattern = re.compile(
            rf"<!-- run_all:{re.escape(name)} -->.*?<!-- /run_all:{re.escape(name)} -->", re.S
        )
        found = pattern.search(doc)
        if found:
            doc = doc[: found.start()] + generated + doc[found.end() :]
        else:
            doc = f"{doc.rstrip()}\n\n## {TITLES.get(name, name)}\n\n{generated}\n"
    return doc


def main(names: list[str]) -> None:
    """Run the named benchmarks (all by default) and update the document.

    Each run replaces its own block in ``docs/BENCHMARKS.md`` and nothing else, so rerunning
    one keeps the others' figures and every note; by default the :data:`NEEDS_GPU` ones run
    only on a GPU machine.
    """
    gpu = shutil.which("nvidia-smi") is not None
    names = names or [
        n for n in TITLES if (HERE / f"bench_{n}.py").is_file() and (gpu or n not in NEEDS_GPU)
    ]
    doc = DOC.read_text() if DOC.is_file() else HEADER
    for name in names:
        doc = assemble(doc, {name: run(name)})
        tmp = temp_path(DOC)  # each finished benchmark is kept, even if a later one fails
        tmp.write_text(doc)
        commit(tmp, DOC)
    print(doc)


if __name__ == "__main__":
    main(sys.argv[1:])
