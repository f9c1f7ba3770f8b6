# Episodes already on disk, e.g. real recordings written by stage=import: nothing is collected
defaults:
  - data_schema

source: recorded
root: outputs/data/recorded
demos_dir: ${data.root}/demos
cae_trials_dir: ${data.root}/cae_trials
cache_dir: ${data.root}/cache
num_demos: 5
num_heldout_demos: 0   # recorded: split the demos by policy.split instead
num_cae_trials: 20
compression: lzf   # or gzip: ~1.2x smaller on noisy frames, ~3x slower to write
