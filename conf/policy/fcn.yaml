# A fully connected head, for vector fusions (fusion=flatten, fusion=proprio_only).
defaults:
  - policy_schema
  - head: fcn_head_schema

name: fcn
head:
  hidden: [256, 256]
# what the head predicts: absolute (the commanded poses, the paper's), or delta (their
# displacement from the measured poses; the policy adds it back)
target: absolute
step_fraction: 1.0        # target=delta: part of the displacement executed per step
state_noise: [0.0, 0.0]   # stds of the training perturbation of the measured poses (m, rad)
# action chunking (beyond the paper, after ACT): predict the next `chunk` frames' commands
# at once (40 frames: 0.67 s); the policy executes the mean of every live chunk's prediction
# for the current frame, weighted exp(decay * age in steps). chunk: 1 is the paper's head.
chunk: 40
ensemble_decay: 0.05
monitor: val/loss_next    # the best checkpoint's: the next command's loss (val/loss: the chunk's)
lambda_rel: 1.0
optimizer:
  lr: 1.0e-3
batch_size: 64
max_epochs: 200
