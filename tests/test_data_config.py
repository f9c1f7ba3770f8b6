"""The data, preprocess and importer config groups, composed as run.py composes them."""

from __future__ import annotations

import pytest
from hydra.errors import ConfigCompositionException

from tactile_lfd.data.schema import ImportFormat


def test_defaults_are_the_papers_on_a_cpu(compose_cfg):
    cfg = compose_cfg()
    assert cfg.data.source == "sim" and cfg.data.num_demos == 5 and cfg.data.num_cae_trials == 20
    assert cfg.data.demos_dir == "outputs/data/demos"
    assert cfg.preprocess.image_size == 64 and cfg.preprocess.command_median_kernel == 5
    assert cfg.importer.format == ImportFormat.rosbag
    assert cfg.importer.topics.tactile_left == "/tactip_left/image_raw"
    assert cfg.importer.dst is None  # the folder data=recorded reads (test_data_export.py)


def test_paper_preprocessing_and_video_import_options(compose_cfg):
    cfg = compose_cfg("preprocess=paper", "importer=video_csv", "importer.src=/recordings")
    assert cfg.preprocess.image_size == 256 and cfg.preprocess.image_median_kernel == 5
    assert cfg.importer.format == ImportFormat.video_csv and cfg.importer.src == "/recordings"


def test_import_overrides_from_the_command_line(compose_cfg):
    cfg = compose_cfg(
        "importer.format=video_csv", "importer.dst=/tmp/eps", "importer.topics.pose_left=/l"
    )
    assert cfg.importer.format == ImportFormat.video_csv
    assert cfg.importer.topics.pose_left == "/l" and cfg.importer.dst == "/tmp/eps"


@pytest.mark.parametrize(
    "override",
    ["importer.format=rosbg", "preprocess.image_size=big", "data.num_demoz=3", "importer.fps=x"],
)
def test_bad_values_fail_at_compose_time(compose_cfg, override):
    with pytest.raises(ConfigCompositionException):
        compose_cfg(override)
