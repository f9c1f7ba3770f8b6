"""Video frames of the task (the scene camera beside both tactile frames) and their files.

A frame (:func:`video_frame`) outlines the object in the scene image (:data:`OUTLINE_RGB`,
from the camera's segmentation image: the pale vial on the pale desk stands out; nothing of
the model changes) and labels the tactile frames ``left TacTip`` (top) and ``right TacTip``
(:data:`TACTILE_LABELS`). Every picture of the scene uses it: the evaluation's videos, the
preview's video and PNGs, the README's ``docs/images/scene.jpg``.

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
import mujoco
import numpy as np

from tactile_lfd.media import H264Writer as H264Writer
from tactile_lfd.sim.physics import Physics

SCENE_CAMERA = "scene"
OBJECT_GEOM = "object"
"""The geom :func:`video_frame` outlines: the object to grasp."""
OUTLINE_RGB = (255, 110, 0)
"""The object's outline: orange, against the desk's greys and the tips' white and black."""
TACTILE_LABELS = ("left TacTip", "right TacTip")
"""The labels of the tactile frames beside the scene, top to bottom."""
NO_GL_HINT = (
    "rendering the scene needs an OpenGL backend: set MUJOCO_GL=egl (headless GPU or Mesa) "
    "or MUJOCO_GL=osmesa before importing dm_control or tactile_lfd.sim"
)


def render_scene(
    physics: Physics, width: int = 640, height: int = 480, camera: str = SCENE_CAMERA,
    outline: str | None = None,
) -> np.ndarray:
    """An RGB image of the scene.

    Args:
        physics: The scene's physics.
        width: Image width, pixels (at most the model's offscreen width, 1280).
        height: Image height, pixels (at most 960).
        camera: A camera of the scene: ``scene`` (three-quarter view), ``front`` (along the
            object's axis) or ``top``.
        outline: A geom whose visible silhouette is outlined in :data:`OUTLINE_RGB`
            (:func:`outlined`); ``None``: none.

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
        view = physics.camera(camera, width, height)
        image = view.render().copy()  # a view of the camera's buffer, which renders reuse
        if outline is None:
            return image
        segments = view.render(segmentation=True)
    except Exception as error:  # GL failures surface as many types (AttributeError, FatalError)
        backend = os.environ.get("MUJOCO_GL", "<unset>")
        raise RuntimeError(f"{NO_GL_HINT} (MUJOCO_GL={backend}): {error}") from error
    geom = physics.model.name2id(outline, "geom")
    mask = (segments[..., 0] == geom) & (segments[..., 1] == int(mujoco.mjtObj.mjOBJ_GEOM))
    return outlined(image, mask)


def outlined(image: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """``image`` with a ring of :data:`OUTLINE_RGB` just outside ``mask``.

    Args:
        image: ``(H, W, 3)`` uint8.
        mask: ``(H, W)`` bool, the pixels to outline.

    Returns:
        A copy of ``image``; the ring is ``max(1, H // 240)`` pixels wide.
    """
    width = max(1, image.shape[0] // 240)
    kernel = np.ones((2 * width + 1, 2 * width + 1), np.uint8)
    ring = (cv2.dilate(mask.astype(np.uint8), kernel) > 0) & ~mask
    result = image.copy()
    result[ring] = OUTLINE_RGB
    return result


def labelled(image: np.ndarray, text: str) -> np.ndarray:
    """``image`` with ``text`` in its top-left corner, white on a dark shadow, sized to it."""
    result = np.ascontiguousarray(image).copy()
    scale = result.shape[0] / 400
    thickness = max(1, round(2 * scale))
    origin = (max(2, round(8 * scale)), max(8, round(30 * scale)))
    cv2.putText(result, text, origin, cv2.FONT_HERSHEY_SIMPLEX, scale, (0, 0, 0),
                thickness + 2, cv2.LINE_AA)
    cv2.putText(result, text, origin, cv2.FONT_HERSHEY_SIMPLEX, scale, (255, 255, 255),
                thickness, cv2.LINE_AA)
    return result


def side_by_side(
    scene: np.ndarray, tactile_left: np.ndarray, tactile_right: np.ndarray,
    labels: tuple[str, str] | None = TACTILE_LABELS,
) -> np.ndarray:
    """The scene with the left and right tactile frames stacked on its right.

    Args:
        scene: ``(H, W, 3)`` uint8.
        tactile_left: ``(h, w, 3)`` uint8.
        tactile_right: ``(h, w, 3)`` uint8.
        labels: Written into the left and right frames' corners (:func:`labelled`);
            ``None``: none.

    Returns:
        ``(H, W + w', 3)`` uint8, each tactile frame scaled to height ``H // 2`` and width
        ``w' = round(w H / (2 h))``, left on top; a last row pads an odd ``H``.
    """
    half = scene.shape[0] // 2
    width = round(tactile_left.shape[1] * half / tactile_left.shape[0])
    panels = [cv2.resize(t, (width, half), interpolation=cv2.INTER_AREA)
              for t in (tactile_left, tactile_right)]
    if labels is not None:
        panels = [labelled(panel, text) for panel, text in zip(panels, labels, strict=True)]
    column = np.concatenate(panels)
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
        ``(height, width + w', 3)`` uint8 (see :func:`side_by_side`): the object outlined,
        the tactile frames labelled (module docstring).
    """
    missing = [k for k in ("tactile_left", "tactile_right") if k not in observation]
    if missing:
        raise KeyError(f"the observation has no {missing}: build the task with render_tactile=True")
    scene = render_scene(physics, width, height, outline=OBJECT_GEOM)
    return side_by_side(scene, observation["tactile_left"], observation["tactile_right"])
