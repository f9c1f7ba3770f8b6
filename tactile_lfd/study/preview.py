"""The ``preview`` stage: the reference roll-and-lift played in the task, recorded.

It builds the configured task, plays the open-loop roll-and-lift of
:mod:`tactile_lfd.sim.open_loop` (privileged: it knows where the object is; a feasibility
check, not a learned policy) and saves what a person wants to look at: a video of the scene
beside both tactile frames, and PNGs of a few moments. It reports the episode's outcome
and the object's highest lift, measured in the simulation, on the console
(:func:`outcome_line`, logged and in the run's summary table) and in ``results.json``; a
progress bar counts the control steps (``preview.progress``).
"""

from __future__ import annotations

import logging
import os
from pathlib import Path
from typing import Any

import cv2
import dm_env
import numpy as np
from omegaconf import DictConfig

from tactile_lfd.data.atomic import temp_path
from tactile_lfd.sim import make_env, open_loop
from tactile_lfd.sim.video import H264Writer, video_frame
from tactile_lfd.workers import StepBar, progress_bar

log = logging.getLogger(__name__)


def outcome_line(result: dict[str, Any]) -> str:
    """``"success, max lift 84.1 mm"`` or ``"failure (dropped), max lift 12.0 mm"``."""
    outcome = result["outcome"]
    said = outcome if outcome == "success" else f"failure ({outcome})"
    return f"{said}, max lift {result['max_lift_mm']:.1f} mm"


def run_preview(cfg: DictConfig, run_dir: Path) -> dict[str, Any]:
    """Play and record the roll-and-lift.

    Args:
        cfg: The composed config (``task``, ``tactile``, ``robot``, ``seed``, ``preview``).
        run_dir: Where ``preview.mp4`` and ``preview_<step>.png`` are written.

    Returns:
        ``outcome``, ``max_lift_mm``, ``steps``, ``video`` (path or ``None``), ``frames``.
    """
    env = make_env(cfg, uncertainty={})  # an open-loop plan: on the nominal rig
    every = max(1, round(1.0 / (env.control_timestep() * cfg.preview.video_fps)))
    frames: list[np.ndarray] = []
    lifts: list[float] = []

    with progress_bar(cfg.preview.progress) as progress:
        bar = StepBar(progress, "preview", env.step_limit)

        def on_step(time_step: dm_env.TimeStep) -> None:
            lifts.append(env.physics.object_lift())
            if not time_step.first():
                bar.advance()
            if cfg.preview.video and len(lifts) % every == 1 % every:
                frames.append(video_frame(env.physics, time_step.observation))

        open_loop.run(env, on_step=on_step)
        result: dict[str, Any] = {
            "outcome": env.task.outcome.value,
            "max_lift_mm": 1000.0 * max(lifts),
            "steps": len(lifts),
            "video": None,
            "frames": [],
        }
        bar.finish(f"preview: {outcome_line(result)}")
    log.info("preview: %s", outcome_line(result))
    if frames:
        result["video"] = str(write_video(run_dir / "preview.mp4", frames, cfg.preview.video_fps))
        picks = np.linspace(0, len(frames) - 1, cfg.preview.frames).round().astype(int)
        for i in picks:
            path = run_dir / f"preview_{i * every:04d}.png"
            cv2.imwrite(str(path), cv2.cvtColor(frames[i], cv2.COLOR_RGB2BGR))
            result["frames"].append(str(path))
    return result


def write_video(path: Path, frames: list[np.ndarray], fps: float) -> Path:
    """Write RGB ``frames`` (each ``(H, W, 3)`` uint8) as an H.264 mp4, atomically.

    Raises:
        OSError: If ffmpeg cannot write the file.
    """
    tmp = temp_path(path).with_suffix(".mp4")
    with H264Writer(tmp, fps) as writer:
        for frame in frames:
            writer.write(frame)
    os.replace(tmp, path)
    return path
