# The paper's preprocessing at its 256x256 images (GPU scale)
defaults:
  - preprocess_schema

image_size: 256
threshold: 128
mask_radius: 0.95
image_median_kernel: 5
ssim_window: 7
command_median_kernel: 5
command_lead: 0.0166667   # s, one frame: the target is the command issued at each frame
chunk_frames: 64
strict: false
