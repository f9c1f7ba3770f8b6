"""Shapes as the paper states them: 16x16x16 latents, (46, 16, 16) input, (1, 8, 8) bottleneck.

Every encoder option's 16x16x16 latents at every image size: ``test_models_config.py``.
"""

import pytest
import torch
from hydra.utils import instantiate
from torch import nn

from tactile_lfd.models.bc_net import build_bc_net
from tactile_lfd.models.cae import ConvAutoencoder
from tactile_lfd.models.fusion import FlattenFusion, ProprioFusion, TileFusion
from tactile_lfd.models.heads import ConvFCNHead, FCNHead
from tactile_lfd.models.layers import halvings

torch.set_num_threads(1)


def conv_layers(module: nn.Module) -> int:
    return sum(isinstance(m, nn.Conv2d | nn.ConvTranspose2d) for m in module.modules())


def test_paper_cae_has_eight_conv_layers(compose_cfg):
    assert conv_layers(instantiate(compose_cfg("encoder=cae").encoder.net)) == 8


@pytest.mark.parametrize("size", [48, 8, 96])
def test_sizes_off_the_power_of_two_ladder_are_refused(size):
    with pytest.raises(ValueError, match=str(size)):
        ConvAutoencoder(size, [8, 8, 16])


def test_too_few_layers_for_the_size_is_refused():
    with pytest.raises(ValueError, match="4 stride-2 stages"):
        ConvAutoencoder(256, [8, 16])


def test_halvings():
    assert [halvings(s, 16) for s in (16, 32, 64, 128, 256)] == [0, 1, 2, 3, 4]


def test_tile_fusion_is_46x16x16_with_the_vector_tiled():
    latents, ssim, proprio = torch.randn(3, 2, 16, 16, 16), torch.randn(3, 2), torch.randn(3, 12)
    fused = TileFusion()(latents, ssim, proprio)
    assert fused.shape == (3, 46, 16, 16) == (3, *TileFusion.output_shape((16, 16, 16)))
    assert torch.equal(fused[:, :16], latents[:, 0]) and torch.equal(fused[:, 16:32], latents[:, 1])
    assert torch.equal(fused[:, 32:44, 5, 7], proprio) and torch.equal(fused[:, 44:, 0, 15], ssim)


def test_flatten_and_proprio_fusions():
    latents, ssim, proprio = torch.randn(3, 2, 16, 16, 16), torch.randn(3, 2), torch.randn(3, 12)
    assert FlattenFusion()(latents, ssim, proprio).shape == (3, 2 * 16**3 + 14)
    assert FlattenFusion.output_shape((16, 16, 16)) == (2 * 16**3 + 14,)
    assert torch.equal(ProprioFusion()(torch.zeros(3, 0), ssim, proprio), proprio)


def test_conv_fcn_head_bottleneck_is_1x8x8(compose_cfg):
    net = build_bc_net(compose_cfg(), (16, 16, 16))
    assert net.input_shape == (46, 16, 16)
    assert net.bottleneck_shape == (1, 8, 8)
    assert net.head.conv(torch.zeros(4, 46, 16, 16)).shape == (4, 1, 8, 8)
    action = net(torch.zeros(4, 2, 16, 16, 16), torch.zeros(4, 2), torch.zeros(4, 12))
    assert action.shape == (4, 12 * net.chunk)  # a chunk of the next frames' commands


def test_heads_refuse_inputs_of_the_wrong_rank():
    with pytest.raises(ValueError, match="fusion=tile"):
        ConvFCNHead((8206,), [16, 1], 8, [64])
    with pytest.raises(ValueError, match="fusion=flatten"):
        FCNHead((46, 16, 16), [64])
