# @package _global_
# Ablation (section III-D, variant=flatten): flatten the latent maps instead of tiling
# the vector over them.
defaults:
  - override /fusion: flatten
  - override /policy: fcn
