"""Training stages on tiny toy data: fast dev runs, overfitting, checkpoints, exact resume."""

import csv

import numpy as np
import pytest
import torch
from hydra.utils import instantiate

from tactile_lfd.models.bc_net import build_bc_net
from tactile_lfd.models.cae import ConvAutoencoder
from tactile_lfd.models.checkpoints import load_checkpoint
from tactile_lfd.models.factory import load_encoder, load_policy
from tactile_lfd.models.figures import image_grid, log_image
from tactile_lfd.models.losses import bc_loss
from tactile_lfd.models.modules import BCModule, CAEModule
from tactile_lfd.models.policy import Policy
from tactile_lfd.models.training import resume_checkpoint, train_bc, train_cae
from tactile_lfd.testing.toy_data import toy_episodes

torch.set_num_threads(1)


pytestmark = pytest.mark.e2e  # Lightning fits


@pytest.fixture(scope="module")
def episodes():
    return toy_episodes(demos=5, cae_trials=3, frames=12, size=64)


@pytest.fixture
def tiny_cfg(compose_cfg, tmp_path):
    def _compose(*overrides):
        return compose_cfg(
            "trainer=debug",
            "encoder=cae_small",
            "encoder.max_epochs=1",
            "encoder.batch_size=16",
            "policy.max_epochs=2",
            "policy.batch_size=16",
            "encoder.num_logged_images=4",
            f"train.latent_cache_dir={tmp_path / 'cache'}",
            *overrides,
        )

    return _compose


def fresh_encoder(cfg):
    torch.manual_seed(0)
    return instantiate(cfg.encoder.net)


def test_cae_fast_dev_run(tiny_cfg, episodes, tmp_path):
    results = train_cae(tiny_cfg("trainer.fast_dev_run=true"), episodes, tmp_path)
    assert 0 <= results["val_mse"] <= 1 and -1 <= results["val_ssim"] <= 1
    assert results["latent_shape"] == [16, 16, 16]


@pytest.mark.parametrize(
    "variant,input_shape,bottleneck",
    [
        ("proposed", [46, 16, 16], [1, 8, 8]),
        ("frozen_tactile", [46, 16, 16], [1, 8, 8]),
        ("proprio_only", [12], [256]),
        ("flatten", [2 * 16**3 + 14], [256]),
    ],
)
def test_bc_fast_dev_run(tiny_cfg, episodes, tmp_path, variant, input_shape, bottleneck):
    cfg = tiny_cfg("trainer.fast_dev_run=true", f"variant={variant}")
    results = train_bc(cfg, episodes, fresh_encoder(cfg), tmp_path)
    assert results["input_shape"] == input_shape and results["bottleneck_shape"] == bottleneck
    assert results["val_loss"] > 0 and results["test_loss"] > 0 and results["test_loss_next"] > 0


def test_cae_stage_writes_checkpoints_figures_and_metrics(tiny_cfg, episodes, tmp_path):
    cfg = tiny_cfg()
    results = train_cae(cfg, episodes, tmp_path)
    stage = tmp_path / "cae"
    assert (stage / "checkpoints" / "last.ckpt").is_file()
    assert results["checkpoint"].startswith(str(stage / "checkpoints" / "best-"))
    assert (stage / "figures" / "cae_reconstructions.png").is_file()
    assert (stage / "figures" / "cae_latents.png").is_file()
    assert "val/ssim" in (stage / "csv" / "version_0" / "metrics.csv").read_text()
    encoder = load_encoder(cfg, results["checkpoint"])
    assert encoder.latent_shape == (16, 16, 16)


def test_image_size_mismatch_is_reported(tiny_cfg, episodes, tmp_path):
    with pytest.raises(ValueError, match="input_size=128"):
        train_cae(tiny_cfg("encoder.net.input_size=128"), episodes, tmp_path)


def test_bc_overfits_one_batch(tiny_cfg, episodes):
    cfg = tiny_cfg("policy.optimizer.lr=3e-3")
    torch.manual_seed(0)
    net = build_bc_net(cfg, (16, 16, 16))
    demo = episodes[0]
    batch = {
        "latents": torch.randn(12, 2, 16, 16, 16),
        "ssim": torch.from_numpy(demo.ssim),
        "proprio": torch.from_numpy(demo.proprio),
        "action": torch.from_numpy(demo.action)[:, None],  # chunks of one frame
    }
    net.fit_normalizers(batch)
    optimizer = instantiate(cfg.policy.optimizer)(net.parameters())

    def loss():
        predicted = net.chunked(net(batch["latents"], batch["ssim"], batch["proprio"]))
        target = net.targets(batch["action"], batch["proprio"])
        return bc_loss(predicted, target, net.action_norm, net.relative_norm, 1.0).total

    first = loss().item()
    for _ in range(150):
        optimizer.zero_grad()
        value = loss()
        value.backward()
        optimizer.step()
    assert loss().item() < first / 10


def test_cae_overfits_one_batch(tiny_cfg, episodes):
    cfg = tiny_cfg("encoder.optimizer.lr=1e-2")
    torch.manual_seed(0)
    module = CAEModule(instantiate(cfg.encoder.net), instantiate(cfg.encoder.optimizer))
    images = torch.from_numpy(episodes[5].tactile[::3, 0, None]).float()
    optimizer = module.configure_optimizers()
    first = module.training_step(images, 0).item()
    for _ in range(200):
        optimizer.zero_grad()
        module.training_step(images, 0).backward()
        optimizer.step()
    assert module.training_step(images, 0).item() < first / 10


def last_weights(run_dir):
    return load_checkpoint(run_dir / "bc" / "checkpoints" / "last.ckpt")


def test_resume_continues_the_same_run(tiny_cfg, episodes, tmp_path):
    uninterrupted_dir, resumed_dir = tmp_path / "a", tmp_path / "b"
    cfg = tiny_cfg("policy.max_epochs=4")
    full = train_bc(cfg, episodes, fresh_encoder(cfg), uninterrupted_dir)
    train_bc(tiny_cfg("policy.max_epochs=2"), episodes, fresh_encoder(cfg), resumed_dir)
    resumed = train_bc(
        tiny_cfg("policy.max_epochs=4", "train.resume=true"),
        episodes,
        fresh_encoder(cfg),
        resumed_dir,
    )
    assert resumed["latents_cached"]
    assert resumed["global_step"] == full["global_step"] > 0
    a, b = last_weights(uninterrupted_dir), last_weights(resumed_dir)
    assert a["global_step"] == b["global_step"] and a["epoch"] == b["epoch"]
    for key, value in a["state_dict"].items():
        torch.testing.assert_close(b["state_dict"][key], value, msg=key)
    assert resumed["val_loss"] == pytest.approx(full["val_loss"], rel=1e-5)


def test_resume_from_a_checkpoint_file_only_resumes_its_stage(tiny_cfg, episodes, tmp_path):
    cfg = tiny_cfg()
    train_bc(cfg, episodes, fresh_encoder(cfg), tmp_path)
    last = tmp_path / "bc" / "checkpoints" / "last.ckpt"
    assert resume_checkpoint(str(last), "bc", tmp_path / "other") == str(last)
    assert resume_checkpoint(str(last), "cae", tmp_path / "cae") is None
    assert resume_checkpoint(str(tmp_path), "bc", tmp_path / "other") == str(last)
    assert resume_checkpoint(True, "cae", tmp_path / "cae") is None
    with pytest.raises(FileNotFoundError):
        resume_checkpoint(str(tmp_path / "missing.ckpt"), "bc", tmp_path)


@pytest.mark.slow
def test_both_stages_log_to_wandb_offline(tiny_cfg, episodes, tmp_path, monkeypatch):
    monkeypatch.setenv("WANDB_MODE", "offline")
    cfg = tiny_cfg("logger=[csv,wandb]")
    encoder = load_encoder(cfg, train_cae(cfg, episodes, tmp_path)["checkpoint"])
    train_bc(cfg, episodes, encoder, tmp_path)
    assert len(list((tmp_path / "cae" / "wandb").glob("offline-run-*"))) == 1
    assert len(list((tmp_path / "bc" / "wandb").glob("offline-run-*"))) == 1


class ImageLogger:
    def __init__(self):
        self.images = []

    def log_image(self, key, images, step):
        self.images.append((key, images[0].shape, step))


class WriterLogger:
    def __init__(self):
        self.experiment = self
        self.images = []

    def add_image(self, key, image, step, dataformats):
        self.images.append((key, image.shape, step, dataformats))


def test_figures_go_to_loggers_that_take_images():
    image = np.zeros((5, 7), np.uint8)
    wandb_like, tensorboard_like = ImageLogger(), WriterLogger()
    log_image(wandb_like, "val/latents", image, 3)
    log_image(tensorboard_like, "val/latents", image, 3)
    assert wandb_like.images == [("val/latents", (5, 7), 3)]
    assert tensorboard_like.images == [("val/latents", (5, 7), 3, "HW")]
    log_image(type("CSVLike", (), {"experiment": object()})(), "val/latents", image, 3)


def test_image_grid_layout():
    grid = image_grid(np.zeros((5, 4, 4)), columns=3, pad=1)
    assert grid.shape == (2 * 5 + 1, 3 * 5 + 1) and grid.dtype == np.uint8
    assert grid[1:5, 1:5].max() == 0 and grid[0].min() == 255


@pytest.mark.parametrize("stage", ["cae", "bc"])
def test_mixed_precision_runs(tiny_cfg, episodes, tmp_path, stage):
    cfg = tiny_cfg("trainer.fast_dev_run=true", "trainer.precision=bf16-mixed")
    if stage == "cae":
        assert train_cae(cfg, episodes, tmp_path)["val_mse"] < 1
    else:
        assert train_bc(cfg, episodes, fresh_encoder(cfg), tmp_path)["val_loss"] > 0


def test_default_trainer_with_rich_progress_bar_runs(compose_cfg, episodes, tmp_path):
    cfg = compose_cfg(
        "encoder=cae_small",
        "trainer.fast_dev_run=true",
        f"train.latent_cache_dir={tmp_path / 'cache'}",
    )
    assert cfg.trainer.callbacks[0]._target_.endswith("RichProgressBar")
    assert train_bc(cfg, episodes, fresh_encoder(cfg), tmp_path)["val_loss"] > 0


def test_state_noise_perturbs_training_poses_and_their_delta_targets(tiny_cfg, episodes):
    cfg = tiny_cfg("policy.state_noise=[0.003,0.03]", "policy.target=delta")
    net = build_bc_net(cfg, (16, 16, 16))
    demo = episodes[0]
    batch = {"proprio": torch.from_numpy(demo.proprio).repeat(50, 1)}
    batch["action"] = batch["proprio"][:, None] + 0.001
    module = BCModule(net, instantiate(cfg.policy.optimizer), 1.0, cfg.policy.state_noise)
    torch.manual_seed(0)
    noisy = module._perturbed(batch)
    noise = noisy["proprio"] - batch["proprio"]
    assert noise[:, :3].std().item() == pytest.approx(0.003, rel=0.1)
    assert noise[:, 3:6].std().item() == pytest.approx(0.03, rel=0.1)
    # the label is the same command, seen from the perturbed pose
    target = net.targets(noisy["action"], noisy["proprio"])
    torch.testing.assert_close(target, 0.001 - noise[:, None])
    quiet = BCModule(net, instantiate(cfg.policy.optimizer), 1.0)
    assert quiet._perturbed(batch) is batch


@pytest.mark.parametrize("monitor", ["val/loss_next", "val/loss"])
def test_bc_keeps_the_checkpoint_of_the_monitored_loss(tiny_cfg, episodes, tmp_path, monitor):
    cfg = tiny_cfg("policy.max_epochs=4", "policy.chunk=3", f"policy.monitor={monitor}")
    results = train_bc(cfg, episodes, fresh_encoder(cfg), tmp_path)
    with next((tmp_path / "bc").rglob("metrics.csv")).open() as f:
        rows = [r for r in csv.DictReader(f) if r.get(monitor)]
    per_epoch = {int(r["epoch"]): float(r[monitor]) for r in rows[:4]}  # then the final val
    best_epoch = min(per_epoch, key=per_epoch.get)
    assert results["checkpoint"].endswith(f"best-{best_epoch:03d}.ckpt")


@pytest.mark.parametrize("schedule", ["cosine", "constant"])
def test_a_cosine_schedule_anneals_the_learning_rate_to_zero(
    tiny_cfg, episodes, tmp_path, schedule
):
    cfg = tiny_cfg("policy.max_epochs=4", f"policy.lr_schedule={schedule}")
    train_bc(cfg, episodes, fresh_encoder(cfg), tmp_path)
    last = load_checkpoint(next((tmp_path / "bc").rglob("last.ckpt")))
    (group,) = last["optimizer_states"][0]["param_groups"]
    if schedule == "constant":
        assert last["lr_schedulers"] == [] and group["lr"] == pytest.approx(1e-3)
        return
    (state,) = last["lr_schedulers"]  # in the checkpoint, which a resumed training restores
    assert (state["T_max"], state["last_epoch"]) == (4, 4)
    assert group["lr"] == pytest.approx(0.0, abs=1e-12)


def test_trained_checkpoints_load_without_a_config(tiny_cfg, episodes, tmp_path):
    """``bc/policy.pt`` and the CAE's checkpoint rebuild the trained networks on their own."""
    cfg = tiny_cfg()
    cae = train_cae(cfg, episodes, tmp_path)
    encoder = ConvAutoencoder.from_checkpoint(cae["checkpoint"])
    demo = next(e for e in episodes if e.kind == "demo")
    images = torch.as_tensor(demo.tactile[:4, :1]).float()
    torch.testing.assert_close(
        encoder.encode(images), load_encoder(cfg, cae["checkpoint"]).encode(images)
    )
    bc = train_bc(cfg, episodes, encoder, tmp_path)
    assert bc["policy"] == str(tmp_path / "bc" / "policy.pt")
    expected = load_policy(cfg, encoder, bc["checkpoint"])
    loaded = Policy.from_checkpoint(bc["policy"])
    rng = np.random.default_rng(0)
    for policy in (expected, loaded):
        policy.reset()
    for step in range(3):
        inputs = (*demo.tactile[step], rng.uniform(0.5, 1, 2), rng.normal(size=12))
        np.testing.assert_array_equal(loaded.act(*inputs), expected.act(*inputs))
