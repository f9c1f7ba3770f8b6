# @package _global_
# The embedded default, sized for a 2-core CPU (python run.py: ~10 min): a 128x128 inner
# camera instead of the TacTip's 640x480 (a 640x480 demonstration is ~0.8 GB of frames),
# binary images at 64 px (conf/preprocess/cpu.yaml), 3 CAE epochs (epoch 1 already reaches
# val MSE 0.009 / SSIM 0.97 on this data), BC for policy.max_epochs (conf/policy/).
tactile:
  width: 128
  height: 128
encoder:
  max_epochs: 3
