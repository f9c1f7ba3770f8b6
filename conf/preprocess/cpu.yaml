# The paper's preprocessing at a CPU-sized image (schema: tactile_lfd/data/schema.py)
defaults:
  - preprocess_schema

image_size: 64             # paper: 256 (conf/preprocess/paper.yaml)
threshold: 128
mask_radius: 0.95
image_median_kernel: 1     # pins are ~1.5 px at 64 px: a median filter would erase them
ssim_window: 7
command_median_kernel: 5   # frames (~83 ms at 60 Hz)
command_lead: 0.0166667   # s, one frame: the target is the command issued at each frame
chunk_frames: 64
strict: false
