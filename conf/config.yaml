# The embedded default: `python run.py` runs every stage on it.
defaults:
  - config_schema
  - task: pinch_grasp
  - tactile: tactip
  - robot: floating
  - encoder: cae
  # each fusion picks its head (tile: conv_fcn, flatten/proprio_only: fcn); policy=... overrides
  - fusion: tile
  # only valid fusion x policy pairs have a file in conf/policy/combination/
  - policy/combination: ${fusion}_${policy}
  - trainer: cpu
  - logger: csv
  - data: sim
  - preprocess: cpu
  - importer: rosbag
  - demonstrator: scripted
  # the CAE trials' explorer: the same group, placed at collect.explorer
  - demonstrator@collect.explorer: random_contact
  - eval: default
  - saliency: default
  - _self_
  - experiment: null

seed: 0
# null = the study (collect .. report); or one name (stage=preview) or a list
stage: null

# The CPU scale of the embedded default, over the groups' values (an experiment= file, which
# comes after, may change it): a 128x128 inner camera instead of the TacTip's 640x480 (a
# 640x480 demonstration is ~0.8 GB of frames), binary images at preprocess.image_size=64,
# and 3 CAE epochs (epoch 1 already reaches val MSE 0.009 / SSIM 0.97 on this data).
tactile:
  width: 128
  height: 128
encoder:
  max_epochs: 3

hydra:
  run:
    dir: outputs/runs/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: outputs/multiruns/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}
  job:
    chdir: false
