# @package _global_
# Comparison study (section IV-F): the same network, with touch frozen at the episode's
# first frame in training and in control (its latents and its SSIM).
policy:
  tactile:
    _target_: tactile_lfd.models.tactile_stream.FrozenTactile
