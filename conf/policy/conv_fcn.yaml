# The paper's BC head (section III-D): conv layers (46, 16, 16) -> (1, 8, 8), flatten, FCN -> 12.
defaults:
  - policy_schema
  - head: conv_fcn_head_schema

name: conv_fcn
head:
  conv_channels: [32, 16, 1]
  bottleneck_size: 8
  hidden: [64]
  output_dim: 12
# what the head predicts: delta (the command's displacement from the measured pose; the
# policy adds it back) or absolute (the command itself, which invites copying the proprio)
target: delta
lambda_rel: 1.0
optimizer:
  lr: 1.0e-3
batch_size: 64
max_epochs: 200
