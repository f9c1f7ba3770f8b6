# The default: CSV (metrics.csv, read by the report) and wandb, offline unless WANDB_MODE
# says otherwise. Alternatives: logger=csv, logger=tensorboard, logger=many (all three).
defaults:
  - csv
  - wandb
