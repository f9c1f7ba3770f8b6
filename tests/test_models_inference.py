"""The policy's inference-only paths (encoder, head): the plain path's numbers, faster."""

import copy

import numpy as np
import pytest
import torch
from hydra.utils import instantiate

from tactile_lfd.models.cae import ConvAutoencoder, InferenceEncoder, unit_input
from tactile_lfd.models.inference import FrozenGraph
from tactile_lfd.models.policy import Policy
from tactile_lfd.testing.toy_data import toy_episodes

torch.set_num_threads(1)

TOLERANCE = 1e-6
"""Largest difference allowed from the plain path (bit-identical on this project's CPUs)."""


def images(n, size, seed=0):
    """``n`` toy pin images of both sensors ``(2n, 1, S, S)``, uint8 in {0, 1}."""
    [episode] = toy_episodes(demos=1, cae_trials=0, frames=n, size=size, seed=seed)
    return torch.from_numpy(episode.tactile.reshape(-1, 1, size, size))


def plain(encoder, batch):
    with torch.no_grad():
        return encoder.encode(unit_input(batch))


def test_frozen_latents_equal_the_plain_path_for_one_and_several_environments():
    torch.manual_seed(0)
    encoder = ConvAutoencoder(64, [32, 64, 64, 16]).eval()
    fast = InferenceEncoder(encoder)
    for n in (1, 3, 1):  # one step of both sensors, then a batch of three environments
        batch = images(n, 64, seed=n)
        latents = fast(batch)
        assert latents.shape == (2 * n, 16, 16, 16) and latents.is_inference()
        torch.testing.assert_close(latents, plain(encoder, batch), rtol=0, atol=TOLERANCE)
        torch.testing.assert_close(fast(batch * 255), latents, rtol=0, atol=0)


def test_grey_images_pass_as_they_are_and_their_dtype_gets_its_own_graph():
    """Floating images are grey levels in [0, 1] (``preprocess.threshold=null``), integer
    ones binary; one encoder fed both keeps a frozen graph for each dtype's branch."""
    torch.manual_seed(0)
    grey = torch.rand(4, 1, 32, 32)
    binary = (grey > 0.5).to(torch.uint8)
    assert torch.equal(unit_input(grey), grey) and torch.equal(unit_input(binary), binary.float())
    assert torch.equal(unit_input(binary * 255), binary.float())
    encoder = ConvAutoencoder(32, [8, 16]).eval()
    fast = InferenceEncoder(encoder)
    for batch in (binary, grey, binary):
        torch.testing.assert_close(fast(batch), plain(encoder, batch), rtol=0, atol=TOLERANCE)
    assert not torch.equal(fast(grey), fast(binary))


def test_new_weights_rebuild_the_frozen_graph_and_copies_build_their_own():
    torch.manual_seed(0)
    encoder = ConvAutoencoder(32, [8, 16]).eval()
    fast, batch = InferenceEncoder(encoder), images(1, 32)
    before = fast(batch)
    encoder.load_state_dict({k: 2 * v for k, v in encoder.state_dict().items()})
    after = fast(batch)
    assert not torch.equal(before, after)
    torch.testing.assert_close(after, plain(encoder, batch), rtol=0, atol=TOLERANCE)
    twin = copy.deepcopy(fast)
    assert twin.encoder is not encoder
    torch.testing.assert_close(twin(batch), after, rtol=0, atol=0)


def test_training_mode_and_frozen_false_take_the_plain_path():
    torch.manual_seed(0)
    encoder = ConvAutoencoder(32, [8, 16])
    batch = images(1, 32)
    for fast in (InferenceEncoder(encoder.train()), InferenceEncoder(encoder.eval(), False)):
        latents = fast(batch)
        assert latents.is_inference() and not latents.requires_grad
        torch.testing.assert_close(latents, plain(encoder, batch), rtol=0, atol=0)


def test_policy_acts_the_same_on_either_path(compose_cfg):
    cfg = compose_cfg("encoder=cae_small", values={"policy.chunk": 4})
    torch.manual_seed(0)
    policy = Policy.from_config(cfg, instantiate(cfg.encoder.net))
    [episode] = toy_episodes(demos=1, cae_trials=0, frames=4, size=cfg.preprocess.image_size)
    actions = {}
    for frozen in (False, True):
        policy.inference_encoder.frozen = frozen
        policy.reset()
        actions[frozen] = [
            policy.act(
                episode.tactile[t, 0], episode.tactile[t, 1], episode.ssim[t], episode.proprio[t]
            )
            for t in range(4)
        ]
    np.testing.assert_allclose(actions[True], actions[False], rtol=0, atol=1e-6)


def eager_head(net, inputs):
    with torch.no_grad():
        return net.decode(net(*inputs), inputs[2])


@pytest.mark.parametrize("variant", ["proposed", "flatten", "proprio_only"])
def test_the_frozen_head_gives_the_eager_heads_numbers_bit_for_bit(compose_cfg, variant):
    """The head's graph is only frozen (not optimised), so it rounds as the eager head; it
    follows in-place changes of the normalisers (buffers) as of the weights."""
    cfg = compose_cfg("encoder=cae_small", f"variant={variant}", values={"policy.chunk": 4})
    torch.manual_seed(0)
    policy = Policy.from_config(cfg, instantiate(cfg.encoder.net))
    net, head = policy.net, policy.inference_head
    latents = torch.randn(1, 2, *policy.encoder.latent_shape) if net.uses_tactile else \
        torch.zeros(1, 0)
    for step in range(3):
        inputs = (latents + step, torch.rand(1, 2), torch.randn(1, 12))
        out = head(*inputs)
        assert out.shape == (1, 4, 12) and out.is_inference()
        assert torch.equal(out, eager_head(net, inputs))
    net.proprio_norm.mean.add_(0.5)
    assert torch.equal(head(*inputs), eager_head(net, inputs))
    assert not torch.equal(head(*inputs), out)


def test_a_module_in_training_or_with_forward_hooks_runs_eagerly():
    """A frozen graph would skip the hooks (the saliency stage captures the BC network's
    inputs with one) and train-mode behaviour: either takes the plain path."""
    torch.manual_seed(0)
    module = torch.nn.Sequential(torch.nn.Linear(3, 4), torch.nn.Dropout(0.5)).eval()
    graph, x = FrozenGraph(module), torch.randn(2, 3)
    seen = []
    handle = module[0].register_forward_hook(lambda m, args, out: seen.append(out))
    assert torch.equal(graph(x), module[0](x)) and len(seen) == 2  # the graph's call, ours
    handle.remove()
    frozen = graph(x)
    assert graph._graph is not None and len(seen) == 2 and torch.equal(frozen, module(x))
    module.train()
    assert not torch.equal(graph(x), frozen)  # dropout: the eager module in training mode
