"""The packaged command line: a wheel carries the configs and runs from any folder."""

from __future__ import annotations

import importlib.util
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def run(args, cwd, **env):
    environment = {**os.environ, "MUJOCO_GL": "egl", **env}
    done = subprocess.run(args, cwd=cwd, env=environment, capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
    return done.stdout


@pytest.mark.e2e
def test_a_built_wheel_composes_its_packaged_configs_from_any_folder(tmp_path):
    source = tmp_path / "source"  # a copy, so the build leaves the checkout as it is
    source.mkdir()
    for name in ("pyproject.toml", "README.md"):
        shutil.copy2(ROOT / name, source / name)
    ignore = shutil.ignore_patterns("__pycache__", "*.egg-info")
    for name in ("conf", "tactile_lfd"):
        shutil.copytree(ROOT / name, source / name, symlinks=True, ignore=ignore)
    isolation = [] if importlib.util.find_spec("setuptools") is None else ["--no-build-isolation"]
    run([sys.executable, "-m", "pip", "wheel", "--no-deps", *isolation, ".", "-w", "dist", "-q"],
        source)
    [wheel] = (source / "dist").glob("tactile_lfd-*.whl")
    site = tmp_path / "site"
    run([sys.executable, "-m", "pip", "install", "--no-deps", "--target", str(site), "-q",
         str(wheel)], tmp_path)
    assert not (site / "tactile_lfd" / "conf").is_symlink()
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    where = run([sys.executable, "-c", "import tactile_lfd; print(tactile_lfd.__file__)"],
                elsewhere, PYTHONPATH=str(site))
    assert Path(where.strip()).is_relative_to(site)
    for command in ([sys.executable, "-m", "tactile_lfd"], [str(site / "bin" / "tactile-lfd")]):
        printed = run([*command, "--cfg", "job", "task=pinch_grasp_regrasp"], elsewhere,
                      PYTHONPATH=str(site))
        assert "name: pinch_grasp_regrasp" in printed and "encoder:" in printed
    assert not (elsewhere / "outputs").exists()
