"""Training batches beyond the machine fail before any stage runs, naming their key."""

import json
import logging

import pytest
import torch

from tactile_lfd.models.memory import (
    BatchMemoryError,
    activation_bytes,
    available_memory,
    check_batch_memory,
    training_batches,
)
from tactile_lfd.study.pipeline import run_stages

MEASURED_PAPER_CAE_MIB = 388
"""Peak memory of a CAE training step at 256 px, batch 32 (docs/BENCHMARKS.md, bench_models)."""


def test_the_estimate_counts_every_layers_output():
    net = torch.nn.Sequential(torch.nn.Linear(3, 5), torch.nn.ReLU(), torch.nn.Linear(5, 2))
    with torch.device("meta"):
        assert activation_bytes(net.to("meta"), torch.empty(1, 3)) == 4 * (3 + 5 + 5 + 2)


def test_the_paper_cae_estimate_covers_its_measured_peak(compose_cfg):
    cae, bc = training_batches(
        compose_cfg("experiment=paper", "trainer=cpu"), ["train_cae", "train_bc"]
    )
    assert (cae.key, cae.batch_size, bc.key) == ("encoder.batch_size", 32, "policy.batch_size")
    assert MEASURED_PAPER_CAE_MIB <= cae.bytes / 2**20 <= 1.5 * MEASURED_PAPER_CAE_MIB
    assert training_batches(compose_cfg("experiment=paper", "trainer=cpu"), ["collect"]) == []


@pytest.mark.parametrize(
    ("key", "stage"), [("encoder.batch_size", "train_cae"), ("policy.batch_size", "train_bc")]
)
def test_a_batch_beyond_the_memory_fails_before_collect_and_names_its_key(
    compose_cfg, tmp_path, key, stage
):
    cfg = compose_cfg(f"data.root={tmp_path / 'data'}", values={key: 10**9})
    with pytest.raises(BatchMemoryError, match=rf"{key}=1000000000: .*GiB of RAM available"):
        run_stages(cfg, tmp_path / "run")
    results = json.loads((tmp_path / "run" / "results.json").read_text())
    assert results["stages"] == {} and not (tmp_path / "data").exists()  # collect never ran
    assert results["error"]["stage"] == stage and f"lower {key}" in results["error"]["message"]


def test_a_batch_over_half_the_memory_warns(compose_cfg, caplog):
    cfg = compose_cfg()
    [estimate] = training_batches(cfg, ["train_cae"])
    free, _ = available_memory("cpu")
    cfg.encoder.batch_size = int(0.75 * free / estimate.sample_bytes)
    with caplog.at_level(logging.WARNING, "tactile_lfd.models.memory"):
        [checked] = check_batch_memory(cfg, ["train_cae"])
    assert checked.batch_size == cfg.encoder.batch_size
    assert "encoder.batch_size" in caplog.text and "over 50%" in caplog.text


@pytest.mark.skipif(torch.cuda.is_available(), reason="this machine has a GPU")
def test_a_gpu_trainer_without_a_gpu_fails_before_collect(compose_cfg, tmp_path):
    cfg = compose_cfg("experiment=paper", f"data.root={tmp_path / 'data'}")
    with pytest.raises(BatchMemoryError, match=r"trainer.accelerator=gpu, .*add trainer=cpu"):
        run_stages(cfg, tmp_path / "run")
    assert not (tmp_path / "data").exists()
