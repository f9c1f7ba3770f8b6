"""The Hydra entry point: compose the packaged configs and run the selected stages.

``python run.py`` (in the repository), ``python -m tactile_lfd`` and the console script
``tactile-lfd`` (any folder, any install) all run :func:`main`. The configs are found as
``pkg://tactile_lfd.conf``: the package's ``conf/`` folder, a link to the repository's
top-level ``conf/`` in a checkout and a copy of it in a built wheel (README, "Packaged
command line").

Examples: ``tactile-lfd`` (every stage on the embedded default), ``tactile-lfd
stage=preview`` (one stage), ``tactile-lfd -m fusion=tile,flatten seed=0,1,2`` (a
multirun), ``tactile-lfd --cfg job`` (print the composed config).
"""

import os

os.environ.setdefault("MUJOCO_GL", "egl")  # offscreen scene camera, before mujoco loads

import hydra  # noqa: E402
from omegaconf import DictConfig  # noqa: E402

from tactile_lfd.config import register_configs, validate  # noqa: E402

CONFIG_PATH = "pkg://tactile_lfd.conf"
"""Where Hydra finds ``config.yaml`` and the groups (the package's ``conf/``)."""

register_configs()


@hydra.main(version_base="1.3", config_path=CONFIG_PATH, config_name="config")
def main(cfg: DictConfig) -> float | None:
    """Run the stages ``cfg.stage`` names in this job's Hydra run directory.

    Returns:
        ``results.json`` at ``cfg.optimized_metric``, for a sweeper (else ``None``).
    """
    from tactile_lfd import versions
    from tactile_lfd.study.context import JobContext
    from tactile_lfd.study.jobs import run_job

    versions.check()
    validate(cfg)  # stage and policy.monitor: the values the schema cannot type
    return run_job(cfg, JobContext.from_hydra())
