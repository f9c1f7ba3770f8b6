"""Video frames of the task (the scene camera beside both tactile frames) and their files.

Scene rendering needs OpenGL (headless: ``MUJOCO_GL=egl``, or ``osmesa``, set before
dm_control is imported); it is used only when asked for. Tactile frames need no GL.

Videos are H.264 in MP4 (:class:`~tactile_lfd.media.H264Writer`, re-exported here: yuv420p,
the index at the front), which browsers play inline (the report's video links); the encoder
is the ffmpeg that ``imageio-ffmpeg`` ships, so nothing needs installing beside pip's
packages.
"""

from __future__ import annotations

import os
from collections.abc import Mapping

import cv2
import numpy as np

from tactile_lfd.media import H264Writer as H264Writer
from tactile_lfd.sim.physics import Physics

SCENE_CAMERA = "scene"
NO_GL_HINT = (
    "rendering the scene needs an OpenGL backend: set MUJOCO_GL=egl (headless GPU or Mesa) "
    "or MUJOCO_GL=osmesa before importing dm_control or tactile_lfd.sim"
)


def render_scene(
    physics: Physics, width: int = 640, height: int = 480, camera: str = SCENE_CAMERA
) -> np.ndarray:
    """An RGB image of the scene.

    Args:
        physics: The scene's physics.
        width: Image width, pixels (at most the model's offscreen width, 1280).
        height: Image height, pixels (at most 960).
        camera: A camera of the scene: ``scene`` (three-quarter view), ``front`` (along the
            object's axis) or ``top``.

    Returns:
        ``(height, width, 3)`` uint8.

    Raises:
        ValueError: If the camera does not exist.
        RuntimeError: If no OpenGL backend works here (the message says how to get one).
    """
    cameras = [physics.model.id2name(i, "camera") for i in range(physics.model.ncam)]
    if camera not in cameras:
        raise ValueError(f"camera {camera!r} is not in the scene; cameras: {cameras}")
    try:
        return physics.render(height=height, width=width, camera_id=camera)
    except Exception as error:  # GL failures surface as many types (AttributeError, FatalError)
        backend = os.environ.get("MUJOCO_GL", "<unset>")
        raise RuntimeError(f"{NO_GL_HINT} (MUJOCO_GL={backend}): {error}") from error


def side_by_side(
    scene: np.ndarray, tactile_left: np.ndarray, tactile_right: np.ndarray
) -> np.ndarray:
    """The scene with the left and right tactile frames stacked on its right.

    Args:
        scene: ``(H, W, 3)`` uint8.
        tactile_left: ``(h, w, 3)`` uint8.
        tactile_right: ``(h, w, 3)`` uint8.

    Returns:
        ``(H, W + w', 3)`` uint8, each tactile frame scaled to height ``H // 2`` and width
        ``w' = round(w H / (2 h))``, left on top; a last row pads an odd ``H``.
    """
    half = scene.shape[0] // 2
    width = round(tactile_left.shape[1] * half / tactile_left.shape[0])
    column = np.concatenate(
        [
            cv2.resize(t, (width, half), interpolation=cv2.INTER_AREA)
            for t in (tactile_left, tactile_right)
        ]
    )
    pad = scene.shape[0] - column.shape[0]
    column = np.pad(column, ((0, pad), (0, 0), (0, 0)))
    return np.concatenate([scene, column], axis=1)


def video_frame(
    physics: Physics, observation: Mapping[str, np.ndarray], width: int = 640, height: int = 480
) -> np.ndarray:
    """One video frame: the scene camera beside the observation's tactile frames.

    Args:
        physics: The scene's physics.
        observation: A time step's observation with ``tactile_left`` and ``tactile_right``
            (the task must render them).
        width: Scene image width.
        height: Scene and frame height.

    Returns:
        ``(height, width + w', 3)`` uint8 (see :func:`side_by_side`).
    """
    missing = [k for k in ("tactile_left", "tactile_right") if k not in observation]
    if missing:
        raise KeyError(f"the observation has no {missing}: build the task with render_tactile=True")
    scene = render_scene(physics, width, height)
    return side_by_side(scene, observation["tactile_left"], observation["tactile_right"])
