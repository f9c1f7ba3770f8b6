"""Every option of every model/training group composes and instantiates; bad configs fail early."""

import importlib.util
from pathlib import Path

import pytest
import pytorch_lightning as pl
import torch
from hydra.errors import ConfigCompositionException, MissingConfigException
from hydra.utils import instantiate

from tactile_lfd.models.bc_net import build_bc_net
from tactile_lfd.models.datamodules import pinned
from tactile_lfd.models.training import build_loggers

torch.set_num_threads(1)

CONF = Path(__file__).resolve().parents[1] / "conf"


def options(group: str) -> list[str]:
    return sorted(p.stem for p in (CONF / group).glob("*.yaml"))


def valid_pairs() -> list[tuple[str, str]]:
    """(fusion, policy) pairs, read from conf/policy/combination/<fusion>_<policy>.yaml."""
    names = set(options("policy/combination"))
    return [(f, p) for f in options("fusion") for p in options("policy") if f"{f}_{p}" in names]


def test_every_fusion_and_policy_option_has_a_valid_pair():
    pairs = valid_pairs()
    assert {f for f, _ in pairs} == set(options("fusion"))
    assert {p for _, p in pairs} == set(options("policy"))


@pytest.mark.parametrize("fusion,policy", valid_pairs())
def test_every_valid_pair_builds_a_net(compose_cfg, fusion, policy):
    cfg = compose_cfg(f"fusion={fusion}", f"policy={policy}")
    net = build_bc_net(cfg, (16, 16, 16))
    out = net(torch.zeros(2, 2, 16, 16, 16), torch.zeros(2, 2), torch.zeros(2, 12))
    assert out.shape == (2, 12 * cfg.policy.chunk)
    assert net.decode(out, torch.zeros(2, 12)).shape == (2, cfg.policy.chunk, 12)
    instantiate(cfg.policy.optimizer)(net.parameters())
    instantiate(cfg.policy.tactile)


@pytest.mark.parametrize("size", [64, 128, 256])
@pytest.mark.parametrize("encoder", options("encoder"))
def test_every_encoder_option_instantiates(compose_cfg, encoder, size):
    """Each option gives the paper's 16x16x16 latents at each image size, and trains."""
    cfg = compose_cfg(f"encoder={encoder}", values={"preprocess.image_size": size})
    net = instantiate(cfg.encoder.net)
    assert net.input_size == size
    assert tuple(net.latent_shape) == (16, 16, 16)
    images = torch.rand(2, 1, size, size)
    latents = net.encode(images)
    assert latents.shape == (2, 16, 16, 16)
    assert net(images).shape == images.shape
    optimizer = instantiate(cfg.encoder.optimizer)(net.parameters())
    loss = net.decode(latents).sub(images).square().mean()
    loss.backward()
    optimizer.step()


@pytest.mark.parametrize("trainer", options("trainer"))
def test_every_trainer_option_instantiates(compose_cfg, trainer, tmp_path):
    overrides = [f"trainer={trainer}"]
    if not torch.cuda.is_available():
        overrides += ["trainer.accelerator=cpu", "trainer.precision=32-true"]
    cfg = compose_cfg(*overrides)
    trainer_obj = instantiate(cfg.trainer, logger=False, default_root_dir=str(tmp_path))
    assert isinstance(trainer_obj, pl.Trainer)


@pytest.mark.parametrize("logger", options("logger"))
def test_every_logger_option_instantiates(compose_cfg, logger, tmp_path):
    cfg = compose_cfg(f"logger={logger}")
    if cfg.logger.tensorboard is not None and importlib.util.find_spec("tensorboard") is None:
        pytest.skip("tensorboard is not installed")
    loggers = build_loggers(cfg.logger, tmp_path)
    assert loggers and all(isinstance(lg, pl.loggers.Logger) for lg in loggers)


def test_several_loggers_at_once(compose_cfg, tmp_path):
    cfg = compose_cfg("logger=[csv,wandb]")
    assert [type(lg).__name__ for lg in build_loggers(cfg.logger, tmp_path)] == [
        "CSVLogger",
        "WandbLogger",
    ]
    assert not build_loggers(compose_cfg("~logger").logger, tmp_path)


def test_wandb_mode_follows_the_environment(compose_cfg, monkeypatch):
    monkeypatch.delenv("WANDB_MODE", raising=False)
    assert compose_cfg("logger=wandb").logger.wandb.mode == "offline"
    monkeypatch.setenv("WANDB_MODE", "online")
    assert compose_cfg("logger=wandb").logger.wandb.mode == "online"


@pytest.mark.e2e  # builds every experiment and variant
@pytest.mark.parametrize("group", ["experiment", "variant"])
def test_every_experiment_and_variant_composes_and_builds(compose_cfg, group):
    for option in options(group):
        cfg = compose_cfg(f"{group}={option}")
        assert build_bc_net(cfg, (16, 16, 16))


def test_variants_are_the_deltas_they_claim(compose_cfg):
    proposed = compose_cfg("variant=proposed")
    assert (proposed.fusion.name, proposed.policy.name) == ("tile", "conv_fcn")
    assert proposed.policy.tactile._target_.endswith("LiveTactile")
    frozen = compose_cfg("variant=frozen_tactile")
    assert frozen.policy.tactile._target_.endswith("FrozenTactile")
    assert (frozen.fusion.name, frozen.policy.name) == ("tile", "conv_fcn")
    proprio = compose_cfg("variant=proprio_only")
    assert (proprio.fusion.name, proprio.policy.name) == ("proprio_only", "fcn")
    flatten = compose_cfg("variant=flatten")
    assert (flatten.fusion.name, flatten.policy.name) == ("flatten", "fcn")


def test_quick_is_the_default_scale_and_paper_the_papers(compose_cfg):
    default, quick = compose_cfg(), compose_cfg("experiment=quick")
    assert default == quick
    assert (quick.tactile.width, quick.preprocess.image_size, quick.encoder.max_epochs) == (
        128, 64, 3)
    paper = compose_cfg("experiment=paper")
    assert (paper.tactile.width, paper.tactile.height, paper.preprocess.image_size) == (
        640, 480, 256)
    assert (paper.data.num_demos, paper.data.num_cae_trials) == (5, 20)
    assert (paper.encoder.max_epochs, paper.policy.max_epochs) == (100, 1000)
    assert (paper.trainer.accelerator, paper.trainer.precision) == ("gpu", "16-mixed")
    assert paper.train.num_workers == 4 and pinned(paper.train.pin_memory, "gpu")
    assert not pinned(quick.train.pin_memory, quick.trainer.accelerator)
    assert compose_cfg("experiment=paper", "trainer=cpu").trainer.accelerator == "cpu"


def test_invalid_pair_fails_at_compose_time_listing_the_valid_ones(compose_cfg):
    with pytest.raises(MissingConfigException) as err:
        compose_cfg("fusion=tile", "policy=fcn")
    for fusion, policy in valid_pairs():
        assert f"{fusion}_{policy}" in str(err.value)


@pytest.mark.parametrize(
    "overrides,key",
    [
        (["encoder.net.chanels=[8]"], "encoder.net.chanels"),
        (["policy.lambda_rel=much"], "policy.lambda_rel"),
        (["trainer.max_epoch=3"], "trainer.max_epoch"),
        (["logger=csv", "logger.csv.nme=x"], "logger.csv.nme"),
        # conv_channels belongs to the conv_fcn head's schema only
        (
            ["variant=flatten", "policy.head.conv_channels=[4]"],
            "policy.head.conv_channels",
        ),
    ],
)
def test_misspelt_keys_and_wrong_types_fail_at_compose_time(compose_cfg, overrides, key):
    with pytest.raises(ConfigCompositionException, match=key):
        compose_cfg(*overrides)


def test_unknown_fusion_lists_the_options(compose_cfg):
    with pytest.raises(MissingConfigException, match="flatten"):
        compose_cfg("fusion=flaten")
