# Episodes recorded in simulation by the collect stage (schema: tactile_lfd/data/schema.py)
defaults:
  - data_schema

source: sim
root: outputs/data
demos_dir: ${data.root}/demos
cae_trials_dir: ${data.root}/cae_trials
cache_dir: ${data.root}/cache
num_demos: 5          # the paper's 5 demonstrations
num_heldout_demos: 2  # more, never trained on: BC validation (demo_1000) and test (demo_1001)
num_cae_trials: 20    # the paper's 20 random-contact trials for the CAE
compression: lzf   # or gzip: ~1.2x smaller on noisy frames, ~3x slower to write
