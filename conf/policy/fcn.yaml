# A fully connected head, for vector fusions (fusion=flatten, fusion=proprio_only).
defaults:
  - policy_schema
  - head: fcn_head_schema

name: fcn
head:
  hidden: [256, 256]
  output_dim: 12
# what the head predicts: delta (the command's displacement from the measured pose; the
# policy adds it back) or absolute (the command itself, which invites copying the proprio)
target: delta
lambda_rel: 1.0
optimizer:
  lr: 1.0e-3
batch_size: 64
max_epochs: 200
