# @package _global_
# Comparison study (section IV-F): an FCN on the two end-effector poses only.
defaults:
  - override /fusion: proprio_only
  - override /policy: fcn
