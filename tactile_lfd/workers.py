"""The project's one worker pool: episodes run in processes, results yielded as they finish.

:func:`run_in_workers` serves collection (:mod:`tactile_lfd.demos.collect`) and closed-loop
evaluation (:mod:`tactile_lfd.evaluation.runner`, which the expert's success rates use
too):

- one worker (or at most one task) runs in this process, one task after another, without
  a pool: also inside a launcher's worker (e.g. joblib's), where a nested pool may not start;
- otherwise ``workers`` processes of a ``spawn`` (or ``forkserver``) context, each of which
  builds its state once (``setup(context)``: e.g. an agent from a config and picklable
  weights) and then runs tasks one at a time (``fn(state, task)``), in any order;
- ``torch_threads`` (if given) is torch's thread count in each worker, and in this process
  while the tasks run (restored afterwards);
- a task whose worker dies (a crash in native code breaks the pool, and every unfinished
  task with it) yields ``on_lost(task, error)``, or raises without ``on_lost``; a pool that
  breaks before any task finished could not start its workers: that is an error, never a
  result.

:func:`progress_bar` is the progress display both show (and every other long stage;
:class:`StepBar` counts one episode's control steps in it).
"""

from __future__ import annotations

import multiprocessing
import os
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from typing import Any, TypeVar

from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeElapsedColumn

Task = TypeVar("Task")
Result = TypeVar("Result")

_worker: tuple[Callable[[Any, Any], Any], Any] | None = None
"""This worker process's task function and state (set by :func:`_init_worker`)."""


def available_cores() -> int:
    """Cores this process may run on."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()


def _identity(context: Any) -> Any:
    return context


def _set_torch_threads(threads: int | None) -> int | None:
    """Set torch's thread count (if ``threads`` is given); return the previous one."""
    if threads is None:
        return None
    import torch

    previous = torch.get_num_threads()
    torch.set_num_threads(threads)
    return previous


def _init_worker(
    fn: Callable[[Any, Any], Any], setup: Callable[[Any], Any], context: Any,
    torch_threads: int | None,
) -> None:
    """Build this worker's state once (pool initializer)."""
    global _worker
    _set_torch_threads(torch_threads)
    _worker = (fn, setup(context))


def _run_in_worker(task: Any) -> Any:
    fn, state = _worker
    return fn(state, task)


def run_in_workers(
    fn: Callable[[Any, Task], Result],
    tasks: Sequence[Task],
    workers: int,
    *,
    context: Any = None,
    setup: Callable[[Any], Any] = _identity,
    start_method: str = "spawn",
    torch_threads: int | None = None,
    on_lost: Callable[[Task, BaseException], Result] | None = None,
    what: str = "task",
) -> Iterator[Result]:
    """Run ``fn(state, task)`` for every task; yield each result as it completes.

    Args:
        fn: A module-level function (workers import it), ``(state, task) -> result``.
        tasks: Picklable tasks.
        workers: Processes; 1 or less (or at most one task): in this process.
        context: Picklable; sent once to each worker.
        setup: A module-level function ``(context) -> state``, run once per process.
        start_method: The multiprocessing context, ``spawn`` or ``forkserver``.
        torch_threads: Torch's thread count while the tasks run; ``None``: unchanged.
        on_lost: ``(task, error) -> result`` for a task whose worker died; ``None``: raise.
        what: What a task is, for the error message (``episode``).

    Raises:
        RuntimeError: If the pool breaks before any task finished (module docstring).
        BrokenProcessPool: If it breaks later and ``on_lost`` is ``None``.
    """
    if workers <= 1 or len(tasks) <= 1:
        yield from _run_here(fn, tasks, setup, context, torch_threads)
        return
    with ProcessPoolExecutor(
        min(workers, len(tasks)),
        mp_context=multiprocessing.get_context(start_method),
        initializer=_init_worker,
        initargs=(fn, setup, context, torch_threads),
    ) as pool:
        futures = {pool.submit(_run_in_worker, task): task for task in tasks}
        for finished, future in enumerate(as_completed(futures)):
            try:
                result = future.result()
            except BrokenProcessPool as error:
                if not finished:
                    raise RuntimeError(f"the worker pool broke before any {what} finished "
                                       f"(it could not start its workers): {error}") from error
                if on_lost is None:
                    raise
                result = on_lost(futures[future], error)
            yield result


def _run_here(
    fn: Callable[[Any, Task], Result], tasks: Sequence[Task], setup: Callable[[Any], Any],
    context: Any, torch_threads: int | None,
) -> Iterator[Result]:
    """Run ``tasks`` one after another in this process, with ``torch_threads``."""
    previous = _set_torch_threads(torch_threads)
    try:
        state = setup(context)
        for task in tasks:
            yield fn(state, task)
    finally:
        _set_torch_threads(previous)


def progress_bar(enabled: bool = True) -> Progress:
    """The progress display of every long stage (a task per bar; ``M/N``, time).

    Collection, preprocessing, evaluation, the preview and the saliency rollouts show it;
    ``enabled=False`` (their ``progress`` keys) shows nothing.
    """
    return Progress(
        "[progress.description]{task.description}",
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        disable=not enabled,
    )


class StepBar:
    """A bar over one episode's control steps in a :func:`progress_bar` display.

    Args:
        progress: The display.
        description: The bar's label.
        steps: The episode's step limit (``inf``: unknown).
    """

    def __init__(self, progress: Progress, description: str, steps: float) -> None:
        self.progress, self.steps = progress, 0
        self.task = progress.add_task(description, total=steps if steps < float("inf") else None)

    def advance(self) -> None:
        """Count one control step."""
        self.steps += 1
        self.progress.advance(self.task)

    def finish(self, description: str) -> None:
        """End the bar full at the steps taken (episodes end before their limit), relabelled."""
        self.progress.update(self.task, total=self.steps, completed=self.steps,
                             description=description)
