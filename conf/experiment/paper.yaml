# @package _global_
# The paper's scale (section IV-B), meant for a GPU: the TacTip's 640x480 camera, binary
# images at 256 px, 5 demonstrations and 20 CAE trials (the camera and the counts are the
# schemas' defaults), the CAE trained for 100 epochs and the BC network for 1,000 (the
# paper's "100 iterations" and "over 1,000 iterations", read as passes over the data:
# 100 x ~30k images take its ~2 h on a GTX 1080).
# trainer=gpu: one GPU, mixed float16 (trainer.precision=bf16-mixed on an A100/H100);
# the loaders pin their batches (train.pin_memory: null pins them on a GPU) and have
# 4 persistent workers.
#   python run.py experiment=paper                                  # trainer=gpu
#   python run.py experiment=paper trainer=cpu train.num_workers=0  # on the CPU
# A machine without a CUDA device fails before the first stage (tactile_lfd.models.memory).
defaults:
  - override /preprocess: paper
  - override /trainer: gpu

encoder:
  max_epochs: 100
policy:
  max_epochs: 1000
train:
  num_workers: 4
