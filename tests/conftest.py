"""Shared fixtures: the real Hydra config, composed and shrunk for tests."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("WANDB_MODE", "offline")

from collections.abc import Callable  # noqa: E402
from pathlib import Path  # noqa: E402

import pytest  # noqa: E402
from omegaconf import DictConfig  # noqa: E402

from tactile_lfd.testing.configs import composed  # noqa: E402


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """Refuse a ``slow`` test without ``e2e``: ``-m "not e2e"`` would run it.

    A ``-m`` on the command line replaces the default ``-m 'not slow'`` of ``pyproject.toml``,
    so only the ``e2e`` marker keeps a long test out of the unit run.
    """
    unmarked = [item.nodeid for item in items
                if item.get_closest_marker("slow") and not item.get_closest_marker("e2e")]
    if unmarked:
        raise pytest.UsageError(f"slow tests must also be marked e2e: {unmarked}")


@pytest.fixture(scope="session")
def compose_cfg() -> Callable[..., DictConfig]:
    """Compose ``conf/config.yaml`` with overrides, as ``run.py`` would (any fixture scope).

    Cached per overrides for the session (:func:`~tactile_lfd.testing.configs.composed`):
    each call returns a fresh copy; ``values={"eval.episodes": 4}`` sets plain values on it
    as a ``key=value`` override would, without another compose.
    """
    return composed


@pytest.fixture
def save_stage_checkpoints() -> Callable[..., dict]:
    """Save a policy's encoder and BC net as the two training stages' checkpoints.

    Returns ``(policy, folder, optimizer) -> results`` with ``cae.checkpoint`` and
    ``bc.checkpoint``, as ``run_stages`` would hold them.
    """
    import torch

    from tactile_lfd.models.modules import BCModule, CAEModule

    def _save(policy, folder: Path, optimizer) -> dict:
        results = {}
        for stage, module in (("cae", CAEModule(policy.encoder, optimizer)),
                              ("bc", BCModule(policy.net, optimizer, 1.0))):
            path = folder / f"{stage}.ckpt"
            torch.save({"state_dict": module.state_dict(), "stage": stage}, path)
            results[stage] = {"checkpoint": str(path)}
        return results

    return _save


@pytest.fixture
def write_tiny_video() -> Callable[[Path], Path]:
    """Write a 3-frame 64x48 black MP4 at a path (folders created); returns the path."""
    import cv2
    import numpy as np

    def _write(path: Path) -> Path:
        path.parent.mkdir(parents=True, exist_ok=True)
        writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"mp4v"), 30, (64, 48))
        for _ in range(3):
            writer.write(np.zeros((48, 64, 3), np.uint8))
        writer.release()
        return path

    return _write


class RunsCode:
    """Unpickles by running ``touch <marker>``: what a malicious checkpoint would do."""

    def __init__(self, marker: Path) -> None:
        self.marker = marker

    def __reduce__(self) -> tuple:
        import shlex

        return os.system, (f"touch {shlex.quote(str(self.marker))}",)


@pytest.fixture
def write_code_running_checkpoint() -> Callable[..., Path]:
    """Write a checkpoint that creates a marker file when unpickled with code allowed.

    Returns ``(path, marker, contents=None) -> path``: ``contents`` (say a real
    checkpoint's ``state_dict`` and ``stage``) plus an entry whose unpickling runs code.
    """
    import torch

    def _write(path: Path, marker: Path, contents: dict | None = None) -> Path:
        path.parent.mkdir(parents=True, exist_ok=True)
        torch.save({**(contents or {}), "extra": RunsCode(marker)}, path)
        return path

    return _write


@pytest.fixture
def synthetic_dataset(tmp_path: Path):
    """A dataset of two short synthetic demos (``demo_0000``, ``demo_0001``) in ``tmp/src``."""
    from tactile_lfd.data.dataset import Dataset
    from tactile_lfd.testing.synthetic import synthetic_episode

    ds = Dataset(tmp_path / "src", create=True)
    for i in range(2):
        ds.add(synthetic_episode(f"demo_{i:04d}", seconds=0.2, frame_shape=(48, 64), seed=i))
    return ds
