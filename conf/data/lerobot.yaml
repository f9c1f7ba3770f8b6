# A LeRobot v3 dataset as training data (one written by stage=export, or recorded with
# LeRobot with two TacTip video features): python run.py data=lerobot data.repo=PATH
# Its episodes become episode files once, cached under data.cache_dir; which feature holds
# which stream: data.lerobot.* (defaults: tactile_lfd/data/schema.py, LeRobotKeys).
defaults:
  - data_schema

source: lerobot
root: outputs/data/lerobot
num_heldout_demos: 0   # as recorded data: split the demos by policy.split
