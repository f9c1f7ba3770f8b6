"""What every benchmark shares: the results folder, machine facts, tables, saving, ``--tiny``.

``python benchmarks/bench_<name>.py --tiny`` runs every case of a benchmark on sizes that
take seconds (``tests/test_benchmarks.py`` runs each so): its figures mean nothing, so
they go to :data:`TINY_RESULTS`, never to :data:`RESULTS`.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

RESULTS = Path(__file__).resolve().parent / "results"
TINY_RESULTS = Path(tempfile.gettempdir()) / "tactile_lfd-benchmarks-tiny"
"""Where ``--tiny`` runs write (under ``$TMPDIR``)."""


def parse(parser: argparse.ArgumentParser, tiny: Mapping[str, Any]) -> argparse.Namespace:
    """The command line, with ``--tiny`` added: it sets the arguments named in ``tiny``.

    Args:
        parser: The benchmark's own arguments.
        tiny: Argument values that make every case take seconds, e.g. ``{"repeats": 1}``.

    Returns:
        The arguments; ``args.tiny`` says whether they are the tiny ones.
    """
    settings = ", ".join(f"{key}={value}" for key, value in tiny.items())
    parser.add_argument("--tiny", action="store_true",
                        help=f"every case in seconds ({settings}), written to {TINY_RESULTS}")
    args = parser.parse_args()
    if args.tiny:
        vars(args).update(tiny)
    return args


def machine() -> dict[str, Any]:
    """Facts about this machine and its load, stored with every result."""
    return {
        "processor": platform.processor() or platform.machine(),
        "cores": os.cpu_count(),
        "python": platform.python_version(),
        "load_average_1min": os.getloadavg()[0],
    }


def value_table(rows: Sequence[tuple[str, str, str]], results: dict[str, float]) -> str:
    """A Markdown table of ``results[key]`` for each ``(key, label, unit)`` row."""
    lines = ["| Measurement (one core, median) | Value | Unit |", "|---|---:|---|"]
    lines += [f"| {label} | {results[key]:,.1f} | {unit} |" for key, label, unit in rows]
    return "\n".join(lines)


def save(name: str, payload: dict[str, Any], table: str, tiny: bool = False) -> None:
    """Write ``<name>.json`` (with machine facts) and ``<name>.md``; print the table.

    Args:
        name: The benchmark's name (``bench_<name>.py``).
        payload: Its figures.
        table: Its Markdown table.
        tiny: A ``--tiny`` run: write to :data:`TINY_RESULTS` instead of :data:`RESULTS`.
    """
    folder = TINY_RESULTS if tiny else RESULTS
    folder.mkdir(parents=True, exist_ok=True)
    payload = {**payload, "machine": {**machine(), **payload.get("machine", {})}}
    (folder / f"{name}.json").write_text(json.dumps(payload, indent=2) + "\n")
    (folder / f"{name}.md").write_text(table + "\n")
    print(table)
