"""The training stages' cache keys: display settings leave them, real settings change them."""

import pytest

from tactile_lfd.data.artifacts import config_key
from tactile_lfd.data.layout import fingerprint
from tactile_lfd.study.stage_keys import (
    bc_payload,
    cae_payload,
    dagger_payload,
    demonstrator,
    eval_payload,
    policy_key,
    saliency_payload,
)

DATASETS = {"cae_trial": "trials-key", "demo": "demos-key"}
DISPLAY = (
    "trainer.enable_progress_bar=false trainer.callbacks=[]",
    "trainer.enable_model_summary=false",
    "trainer.log_every_n_steps=1",
    "trainer.callbacks=[]",  # trainer=cpu's RichProgressBar
    "trainer.callbacks=[{_target_:pytorch_lightning.callbacks.TQDMProgressBar}]",
)


def keys(cfg) -> tuple[str, str]:
    """The ``train_cae`` and ``train_bc`` keys of ``cfg``."""
    return (config_key(cae_payload(cfg, DATASETS)),
            config_key(bc_payload(cfg, "cae-key", "demos-key")))


@pytest.fixture(scope="module")
def default_keys(compose_cfg):
    return keys(compose_cfg("trainer=cpu"))


@pytest.mark.parametrize("override", [*DISPLAY, pytest.param(" ".join(DISPLAY[:4]), id="all")])
def test_display_settings_keep_the_training_keys(compose_cfg, default_keys, override):
    assert keys(compose_cfg("trainer=cpu", *override.split())) == default_keys


@pytest.mark.parametrize("override", [
    "encoder.max_epochs=7",
    "encoder.optimizer.lr=0.01",
    "trainer.precision=bf16-mixed",
    "trainer.num_sanity_val_steps=0",
    "trainer.callbacks=[{_target_:pytorch_lightning.callbacks.EarlyStopping,monitor:loss}]",
])
def test_settings_of_the_cae_change_its_key(compose_cfg, default_keys, override):
    cae, _ = keys(compose_cfg("trainer=cpu", override))
    assert cae != default_keys[0]


def test_settings_of_bc_change_its_key(compose_cfg, default_keys):
    cae, bc = keys(compose_cfg("trainer=cpu", "policy.max_epochs=3"))
    assert cae == default_keys[0] and bc != default_keys[1]


def test_progress_bars_keep_the_rollout_keys(compose_cfg):
    def rollout_keys(cfg) -> tuple[str, str]:
        return (config_key(eval_payload(cfg, {"bc": "bc-key"})),
                config_key(saliency_payload(cfg, "bc-key")))

    quiet = compose_cfg("eval.progress=false", "saliency.progress=false",
                        "preview.progress=false", "collect.progress=false")
    assert rollout_keys(quiet) == rollout_keys(compose_cfg())
    assert rollout_keys(compose_cfg("saliency.episodes=3"))[1] != rollout_keys(quiet)[1]


@pytest.mark.parametrize("override", ["policy.ensemble_decay=0.0", "policy.replan_every=10"])
def test_inference_settings_leave_the_bc_key_and_enter_the_rollouts(
    compose_cfg, default_keys, override
):
    cfg = compose_cfg("trainer=cpu", override)
    assert keys(cfg) == default_keys  # a sweep of the decay trains one network
    default = compose_cfg("trainer=cpu")
    # replanning every step, the default, keeps the roll-outs' keys of before it existed
    assert "replan_every" not in policy_key(default, "bc-key")
    for payload in (lambda c: eval_payload(c, policy_key(c, "bc-key")),
                    lambda c: saliency_payload(c, "bc-key"),
                    lambda c: dagger_payload(c, "bc-key")):
        assert config_key(payload(cfg)) != config_key(payload(default))


def test_the_arms_expert_keys_leave_the_floating_rigs_keys_and_level_tips_the_old_ones(
    compose_cfg
):
    floating = compose_cfg("trainer=cpu")
    assert fingerprint(compose_cfg("trainer=cpu", "demonstrator.params.arm_pitch=0.3"),
                       "demo") == fingerprint(floating, "demo")  # not read off an arm
    assert "arm_pitch" not in demonstrator(floating)["params"]
    pitched = compose_cfg("trainer=cpu", "robot=panda")
    assert demonstrator(pitched)["params"]["arm_pitch"] == 0.15
    level = compose_cfg("trainer=cpu", "robot=panda", "demonstrator.params.arm_pitch=0",
                        "demonstrator.params.arm_pitch_clearance=0")
    # level tips on the arms: the keys of before pitched tips existed
    assert not {"arm_pitch", "arm_pitch_clearance"} & set(demonstrator(level)["params"])
    assert fingerprint(level, "demo") != fingerprint(pitched, "demo")
    assert eval_payload(level, {"expert": demonstrator(level)}) != eval_payload(
        pitched, {"expert": demonstrator(pitched)})


def test_the_arms_slow_downs_at_zero_keep_the_keys_of_the_expert_before_them(compose_cfg):
    """Without the lift's and the big roll's slow-downs the arms' data keeps its keys."""
    before = compose_cfg("trainer=cpu", "robot=panda", "demonstrator.params.arm_lift_ease=0",
                         "demonstrator.params.arm_big_roll_ease=0",
                         "demonstrator.params.arm_slim_radius=0.007")
    assert not {"arm_lift_ease", "arm_big_roll_ease", "arm_slim_radius"} & set(
        demonstrator(before)["params"])
    today = compose_cfg("trainer=cpu", "robot=panda")
    assert demonstrator(today)["params"]["arm_lift_ease"] == 0.4
    assert fingerprint(before, "demo") != fingerprint(today, "demo")
    assert "arm_lift_ease" not in demonstrator(compose_cfg("trainer=cpu"))["params"]


def test_the_knock_off_revision_enters_rollouts_and_datasets_recorded_with_it(
    compose_cfg, monkeypatch
):
    from tactile_lfd.data import layout
    from tactile_lfd.study import stage_keys

    default = compose_cfg("trainer=cpu")
    regrasp = compose_cfg("trainer=cpu", "task=pinch_grasp_regrasp")
    before = {"demo": fingerprint(default, "demo"), "regrasp": fingerprint(regrasp, "demo"),
              "eval": config_key(eval_payload(default, {"expert": demonstrator(default)}))}
    for module in (layout, stage_keys):
        monkeypatch.setattr(module, "KNOCK_OFF_REVISION", 99)
    assert fingerprint(default, "demo") == before["demo"]  # no knock-off: the same episodes
    assert fingerprint(regrasp, "demo") != before["regrasp"]
    assert config_key(eval_payload(default, {"expert": demonstrator(default)})) != before["eval"]


def test_the_desk_aware_touch_leaves_the_demonstrations_keys_while_off(compose_cfg):
    # touch_steepest=null (the default) is the expert of before it existed, on both rigs
    for robot in ("floating", "panda"):
        off = compose_cfg("trainer=cpu", f"robot={robot}")
        assert "touch_steepest" not in demonstrator(off)["params"]
        steep = compose_cfg("trainer=cpu", f"robot={robot}",
                            "demonstrator.params.touch_steepest=0.785")
        assert demonstrator(steep)["params"]["touch_steepest"] == 0.785
        assert fingerprint(steep, "demo") != fingerprint(off, "demo")


@pytest.mark.parametrize("key, value", [("ssim_feature", "log_dissimilarity"),
                                        ("lr_schedule", "cosine")])
def test_a_key_added_later_leaves_the_bc_key_at_its_default(
    compose_cfg, default_keys, key, value
):
    # so the networks cached before the key existed keep their keys
    assert key not in bc_payload(compose_cfg("trainer=cpu"), "c", "d")["policy"]
    cfg = compose_cfg("trainer=cpu", f"policy.{key}={value}")
    assert bc_payload(cfg, "c", "d")["policy"][key] == value
    assert keys(cfg)[1] != default_keys[1]
