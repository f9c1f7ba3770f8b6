"""The saliency stage: attribution sums, modality weights, stage segmentation, a real rollout."""

import json
import re

import numpy as np
import pytest
import torch
from hydra.utils import instantiate

from tactile_lfd.data.atomic import write_json_atomic
from tactile_lfd.evaluation.protocols import plan
from tactile_lfd.models.normalizer import Normalizer
from tactile_lfd.models.policy import Policy
from tactile_lfd.report.writer import write_report
from tactile_lfd.saliency.attribution import (
    attribute,
    bc_normalizers,
    executed_outputs,
    group_sizes,
    group_sums,
    modality_weights,
)
from tactile_lfd.saliency.grasp_stages import STAGES, segment, spans, stage_means
from tactile_lfd.saliency.stage import saliency_specs, saliency_stage
from tactile_lfd.study.pipeline import run_stages

pytestmark = pytest.mark.e2e  # policy rollouts and the saliency stage


TINY = ("tactile.width=64", "tactile.height=48", "preprocess.image_size=32",
        "encoder=cae_small", "eval.time_limit=0.25", "saliency.episodes=1")


def fitted(features, dim, shape, generator):
    """A normaliser fitted on random data of ``shape`` (non-trivial mean and std)."""
    return Normalizer(features, dim=dim).fit(3 + 2 * torch.randn(shape, generator=generator))


def test_gradient_x_input_of_a_linear_network_is_its_contributions():
    g = torch.Generator().manual_seed(0)
    norms = {"latents": fitted(4, 2, (50, 2, 4, 3, 3), g), "ssim": fitted(2, 1, (50, 2), g),
             "proprio": fitted(12, 1, (50, 12), g)}
    inputs = {"latents": torch.randn(1, 2, 4, 3, 3, generator=g),
              "ssim": torch.rand(1, 2, generator=g), "proprio": torch.randn(1, 12, generator=g)}
    z = {name: norms[name](x).flatten(1) for name, x in inputs.items()}
    weights = {name: torch.randn(12, v.shape[1], generator=g) for name, v in z.items()}

    def linear(**x):  # y = sum_g A_g norm_g(x_g) + b, in normalised units
        return sum(norms[n](x[n]).flatten(1) @ weights[n].T for n in weights) + 0.5

    contributions = {n: weights[n] * z[n] for n in z}  # (K, features): A_ki z_i
    total = sum(c.sum(1) for c in contributions.values())
    assert torch.allclose(total + 0.5, linear(**inputs)[0], atol=1e-4)
    for method, expected in (("grad_x_input", contributions), ("gradient", weights)):
        importance = attribute(linear, inputs, norms, method)
        for name, x in inputs.items():
            assert importance[name].shape == x.shape[1:]
            assert torch.allclose(importance[name].flatten(), expected[name].abs().sum(0),
                                  atol=1e-4), (method, name)
    sums = group_sums(attribute(linear, inputs, norms))
    assert sums["tactile"] == pytest.approx(sums["latents_left"] + sums["latents_right"]
                                            + sums["ssim"], rel=1e-5)
    assert group_sizes(importance) == (2 * 4 * 9 + 2, 12)


def test_attribution_of_the_real_network_matches_one_backward_pass_per_output(compose_cfg):
    cfg = compose_cfg(*TINY)
    torch.manual_seed(0)
    net = Policy.from_config(cfg).net
    norms = bc_normalizers(net)
    inputs = {"latents": torch.randn(1, 2, *net.latent_shape), "ssim": torch.rand(1, 2),
              "proprio": torch.randn(1, 12)}
    importance = attribute(net, inputs, norms)
    z = {n: norms[n](x).detach().requires_grad_() for n, x in inputs.items()}
    y = net(**{n: norms[n].inverse(v) for n, v in z.items()})[0]
    expected = {n: torch.zeros_like(v[0]) for n, v in z.items()}
    for k in range(y.numel()):
        grads = torch.autograd.grad(y[k], list(z.values()), retain_graph=True)
        for (n, v), grad in zip(z.items(), grads, strict=True):
            expected[n] += (grad * v)[0].abs()
    for n in inputs:
        assert torch.allclose(importance[n], expected[n], rtol=1e-4, atol=1e-6), n


def test_only_the_first_frame_of_a_chunk_is_attributed(compose_cfg):
    cfg = compose_cfg(*TINY)
    torch.manual_seed(0)
    net = Policy.from_config(cfg).net.eval()
    inputs = {"latents": torch.randn(1, 2, *net.latent_shape), "ssim": torch.rand(1, 2),
              "proprio": torch.randn(1, 12)}
    first = executed_outputs(net)
    assert net.chunk == 40 and first(**inputs).shape == (1, 12)
    torch.testing.assert_close(first(**inputs), net(**inputs)[:, :12])
    ones = attribute(first, inputs, bc_normalizers(net))
    whole = attribute(net, inputs, bc_normalizers(net))
    assert all(0 < ones[n].sum() < whole[n].sum() for n in inputs)


@pytest.mark.parametrize("normalization", ["none", "size", "minmax"])
def test_modality_weights_sum_to_one(normalization):
    tactile, proprio = np.array([0.0, 1.0, 4.0, 3.0, 0.0]), np.array([2.0, 2.0, 1.0, 0.0, 0.0])
    w_i, w_j = modality_weights(tactile, proprio, normalization, sizes=(4, 2))
    np.testing.assert_allclose(w_i + w_j, 1.0)
    assert np.all((w_i >= 0) & (w_i <= 1)) and w_i[-1] == 0.5  # nothing attributed: even
    expected = {"none": 4 / 5, "size": 1 / 1.5, "minmax": 1 / 1.5}[normalization]
    assert w_i[2] == pytest.approx(expected)


def test_stages_of_a_synthetic_grasp():
    steps = np.arange(100)
    touching = steps >= 20
    lift = np.clip((steps - 40.5) * 0.002, 0, 0.06)  # 2 mm/step from step 41 to 60 mm
    labels = segment(touching, lift, hold_height=0.03, lift_start=0.002, settle_fraction=0.9)
    assert spans(labels) == {"pre-grasp": (0, 20), "press": (20, 42),
                             "roll-and-lift": (42, 68), "stabilise": (68, 100)}
    means = stage_means(steps.astype(float), labels)
    assert list(means) == list(STAGES) and means["pre-grasp"] == pytest.approx(9.5)
    # a failed lift (below the task's lift height) never stabilises; no touch: all pre-grasp
    failed = segment(touching, 0.25 * lift, hold_height=0.03)
    assert spans(failed)["stabilise"] is None and spans(failed)["roll-and-lift"] == (45, 100)
    assert set(segment(np.zeros(100, bool), lift, 0.03)) == {0}
    assert stage_means(steps, np.zeros(100, int))["press"] is None


@pytest.mark.parametrize(("fmt", "progress"), [("npz", True), ("json", False)])
def test_saliency_stage_on_a_policy_rollout_writes_figure_arrays_and_report(
    compose_cfg, tmp_path, fmt, progress, save_stage_checkpoints, capsys
):
    cfg = compose_cfg(*TINY, f"saliency.format={fmt}", f"saliency.progress={progress}",
                      "stage=[saliency,report]")
    with pytest.raises(FileNotFoundError, match="train_cae"):
        run_stages(cfg, tmp_path)
    capsys.readouterr()
    torch.manual_seed(0)
    policy = Policy.from_config(cfg)
    # untrained, but its outputs are millimetres about the home pose: the episode runs its course
    policy.net.action_norm.mean.copy_(torch.tensor(list(cfg.robot.home_pose)))
    policy.net.action_norm.std.fill_(1e-3)
    optimizer = instantiate(cfg.encoder.optimizer)
    results = save_stage_checkpoints(policy, tmp_path, optimizer)

    out = saliency_stage(cfg, tmp_path, results)

    [episode] = out["episodes"]
    bar = rf"saliency initial_pose #0: {episode['outcome']} \S* 15/15"  # the rollout's steps
    assert bool(re.search(bar, capsys.readouterr().out)) is progress
    assert episode["seed"] not in {spec.seed for spec in plan(cfg)}  # not an eval episode
    assert episode["seed"] == saliency_specs(cfg)[0].seed and episode["steps"] == 15
    png = tmp_path / episode["figure"]
    assert out["figures"] == ["saliency/saliency_initial_pose_0.png"]
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000
    arrays = tmp_path / episode["arrays"]
    assert arrays.suffix == f".{fmt}"
    trace = (dict(np.load(arrays)) if fmt == "npz"
             else {k: np.array(v) for k, v in json.loads(arrays.read_text()).items()})
    assert trace["action"].shape == (15, 12) and trace["stage"].shape == (15,)
    np.testing.assert_allclose(trace["w_tactile"] + trace["w_proprio"], 1.0)
    assert np.all(trace["importance_tactile"] > 0) and np.all(trace["importance_proprio"] > 0)
    np.testing.assert_allclose(trace["w_tactile"], trace["importance_tactile"]
                               / (trace["importance_tactile"] + trace["importance_proprio"]))
    assert set(out["mean_w_tactile"]) == set(STAGES)
    assert out["mean_w_tactile"]["pre-grasp"] == pytest.approx(trace["w_tactile"].mean())

    write_json_atomic(tmp_path / "results.json", {"stages": {}, "saliency": out})
    _, markdown = write_report(tmp_path)
    assert "saliency/saliency_initial_pose_0.png" in markdown.read_text()
