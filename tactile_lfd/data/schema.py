"""Typed schemas of the ``data``, ``preprocess`` and ``importer`` config groups.

Defaults live here; ``conf/data/``, ``conf/preprocess/`` and ``conf/importer/`` hold each
option's deltas. ``data.source``, ``data.compression`` and the episode kinds are enums, so a
misspelt value fails at compose time, listing the valid ones. The import group
is called ``importer`` because ``import`` is a Python keyword (``cfg.import`` is a syntax
error); the stage that uses it is still ``stage=import``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum, StrEnum

from hydra.core.config_store import ConfigStore


class DataSource(StrEnum):
    """Where episodes come from: simulation (``collect``), on disk, or a LeRobot dataset."""

    sim = "sim"
    recorded = "recorded"
    lerobot = "lerobot"


class Compression(StrEnum):
    """HDF5 filter of episode files (:data:`tactile_lfd.data.episode_io.COMPRESSION`).

    ``lzf`` writes ~3x faster; ``gzip`` is ~1.2x smaller on noisy frames; ``none``.
    """

    lzf = "lzf"
    gzip = "gzip"
    none = "none"


class FrameStorage(StrEnum):
    """How collected episodes store tactile frames (:mod:`tactile_lfd.data.frames`).

    ``state``: the simulated sensor's taxel state per frame (332 numbers), rendered again
    when read and checked bit for bit against each frame's recorded CRC-32; ``raw``: the
    pixels, compressed by ``data.compression`` (what imported recordings always store).
    """

    raw = "raw"
    state = "state"


class EpisodeKind(StrEnum):
    """What an episode is for (:data:`tactile_lfd.data.episode.KINDS`)."""

    demo = "demo"
    cae_trial = "cae_trial"


@dataclass
class LeRobotKeys:
    """The features of a LeRobot dataset that hold each stream (``data=lerobot``).

    ``stage=export export.format=lerobot`` writes these names; a dataset recorded
    elsewhere may name its TacTip cameras otherwise (``data.lerobot.tactile_left=...``).

    Attributes:
        tactile_left: The left TacTip's frames (a ``video`` or ``image`` feature).
        tactile_right: The right TacTip's frames.
        proprio: The measured poses ``(12,)`` (``[p_left, r_left, p_right, r_right]``).
        command: The commanded poses ``(12,)``: the command issued at each frame.
    """

    tactile_left: str = "observation.images.tactile_left"
    tactile_right: str = "observation.images.tactile_right"
    proprio: str = "observation.state"
    command: str = "action"


@dataclass
class DataConfig:
    """Where episodes come from and where datasets and caches live.

    Attributes:
        source: ``sim`` (the ``collect`` stage records episodes in simulation into
            ``demos_dir`` and ``cae_trials_dir``), ``recorded`` (those folders already
            hold episodes, e.g. written by ``stage=import``; nothing is collected) or
            ``lerobot`` (the LeRobot v3 dataset at ``repo``, turned into episodes once and
            cached under ``cache_dir``: :mod:`tactile_lfd.data.importers.lerobot`).
        seed: Seeds the collected episodes, apart from the job's ``seed`` (BC training), so
            that a multirun over ``seed`` trains on the same demonstrations.
        root: The folder of the episodes and caches below.
        demos_dir: The demonstrations' folder.
        cae_trials_dir: The CAE trials' folder.
        cache_dir: Processed datasets and stage artifacts, shared by jobs (file locks).
        num_demos: Training demonstrations: the paper's 5.
        num_cae_trials: Random-contact trials for the CAE: the paper's 20.
        num_heldout_demos: Demonstrations held out of training (``demo_1000``, ...): BC
            validation (``demo_1000``) and test (``demo_1001``); recorded data sets 0 and
            splits the demos by ``policy.split`` instead.
        compression: HDF5 filter of the episode files (:class:`Compression`).
        frames: How the ``collect`` stage's episodes store tactile frames
            (:class:`FrameStorage`): ``state`` (the default: rendered again when read, bit
            for bit; 26x smaller files at 128 px, 450x at 640x480: docs/DATA.md) or ``raw``
            pixels. Imported recordings and DAgger's roll-outs always store pixels.
        lock_timeout: Seconds a job waits for a cache lock held by another job (computing
            the same dataset, processed file, latents or stage artifact) before it fails,
            naming the lock file and its holder (:mod:`tactile_lfd.data.locks`); 6 h,
            longer than any stage at the paper's scale; ``null``: wait for ever.
        repo: ``data=lerobot``: the LeRobot dataset's folder (``meta/info.json`` in it).
        lerobot: ``data=lerobot``: which of its features hold which stream.
    """

    source: DataSource = DataSource.sim
    seed: int = 0
    root: str = "outputs/data"
    demos_dir: str = "${data.root}/demos"
    cae_trials_dir: str = "${data.root}/cae_trials"
    cache_dir: str = "${data.root}/cache"
    num_demos: int = 5
    num_cae_trials: int = 20
    num_heldout_demos: int = 2
    compression: Compression = Compression.lzf
    frames: FrameStorage = FrameStorage.state
    lock_timeout: float | None = 21600.0
    repo: str | None = None
    lerobot: LeRobotKeys = field(default_factory=LeRobotKeys)


@dataclass
class PreprocessConfig:
    """The paper's preprocessing of episodes (section IV-A), see :mod:`tactile_lfd.data.preprocess`.

    ``image_size``, ``threshold``, ``mask_radius``, ``image_median_kernel`` and
    ``ssim_window`` define the tactile features
    (:class:`tactile_lfd.tactile.features.TactileFeatures`); the policy computes
    them with the same values at control time.

    Attributes:
        image_size: Side of the (binary) tactile images: 64 px on the CPU default, the paper's
            256 in ``preprocess=paper``.
        threshold: Binarisation threshold (grey level); ``null`` keeps the masked grey image
            (float32 in ``[0, 1]``), beyond the paper, which binarises: a press too shallow
            to change a binary image (a tip resting on the desk) still shifts and dims pins.
        mask_radius: Circular mask, as a fraction of the image's half side.
        image_median_kernel: Median filter on the binary images (odd; 1 = off): pins are
            ~1.5 px wide at 64 px, where a median filter would erase them (~6 px at 256).
        ssim_window: SSIM window (pixels, odd) of the tactile image difference ``e_t``.
        command_median_kernel: Median filter over the synchronised commands, in frames (odd;
            1 = off; 5 frames: ~83 ms at 60 Hz).
        command_lead: Commands are sampled this many seconds after each frame: one frame
            (1/60 s), so the target is the command issued at each frame (0: the paper's
            alignment).
        chunk_frames: Frames read at once per sensor (bounds memory: 64 raw 640x480 frames
            are 59 MB).
        strict: A bad episode fails the stage (``true``) or is skipped and reported.
    """

    image_size: int = 64
    threshold: int | None = 128
    mask_radius: float = 0.95
    image_median_kernel: int = 1
    ssim_window: int = 7
    command_median_kernel: int = 5
    command_lead: float = 0.0166667
    chunk_frames: int = 64
    strict: bool = False


class ImportFormat(str, Enum):
    """Layouts of real recordings :func:`tactile_lfd.data.importers.import_recordings` reads."""

    rosbag = "rosbag"
    video_csv = "video_csv"


@dataclass
class TopicsConfig:
    """ROS topic names (``sensor_msgs/Image`` or ``CompressedImage``; ``PoseStamped``)."""

    tactile_left: str = "/tactip_left/image_raw"
    tactile_right: str = "/tactip_right/image_raw"
    pose_left: str = "/left_arm/ee_pose"
    pose_right: str = "/right_arm/ee_pose"
    command_left: str = "/left_arm/ee_command"
    command_right: str = "/right_arm/ee_command"


@dataclass
class ImporterConfig:
    """``stage=import``: real recordings at ``src`` become episodes in the folder ``dst``.

    ``src`` is one recording (a ROS 1 ``.bag``, a ROS 2 bag folder, or a video+CSV
    episode folder) or a folder of them; see ``docs/DATA.md`` for the layouts. ``dst``
    ``null`` (the default) is the folder that training with ``data=recorded`` reads for
    ``kind``: ``data.demos_dir`` or ``data.cae_trials_dir`` (so the import needs
    ``data=recorded`` too, with the training's ``data.root``).
    """

    format: ImportFormat = ImportFormat.rosbag
    src: str | None = None
    dst: str | None = None
    kind: EpisodeKind = EpisodeKind.demo
    compression: Compression = "${data.compression}"  # type: ignore[assignment]
    topics: TopicsConfig = field(default_factory=TopicsConfig)
    # rosbag: time messages by their header stamp (true) or by the bag's receive time
    use_header_stamp: bool = True
    # rosbag: message definitions for bags that lack them (ROS 2 before Iron)
    typestore: str = "ros2_humble"
    # video_csv: frame rate used when the folder has no frames.csv
    fps: float = 60.0


class ExportFormat(str, Enum):
    """Dataset formats ``stage=export`` writes (:mod:`tactile_lfd.data.exporters`)."""

    lerobot = "lerobot"
    robomimic = "robomimic"


@dataclass
class ExportConfig:
    """``stage=export``: the episodes the config names, written as a standard dataset.

    Attributes:
        format: ``lerobot`` (a LeRobot v3 dataset folder: parquet frames, one MP4 per
            TacTip, meta) or ``robomimic`` (one HDF5 file, ``data/demo_i/...``).
        dst: The folder (``lerobot``) or file (``robomimic``, e.g. ``pinch.hdf5``) to
            write; it must not exist yet.
        kinds: Which episodes: ``demo`` (the demonstrations, held-out ones included) and
            ``cae_trial`` (the CAE trials), in this order.
        lossless: ``lerobot``: store the TacTip videos as lossless RGB H.264 (every pixel
            kept, several times larger) instead of yuv420p at ``crf``.
        crf: ``lerobot``: x264's quality of the yuv420p videos (0-51; lower: better).
    """

    format: ExportFormat = ExportFormat.lerobot
    dst: str | None = None
    kinds: list[EpisodeKind] = field(
        default_factory=lambda: [EpisodeKind.demo, EpisodeKind.cae_trial])
    lossless: bool = False
    crf: int = 18


def register_data_configs(cs: ConfigStore) -> None:
    """Store the ``data``, ``preprocess`` and ``importer`` schemas (named ``<group>_schema``)."""
    cs.store(group="data", name="data_schema", node=DataConfig)
    cs.store(group="preprocess", name="preprocess_schema", node=PreprocessConfig)
    cs.store(group="importer", name="importer_schema", node=ImporterConfig)
