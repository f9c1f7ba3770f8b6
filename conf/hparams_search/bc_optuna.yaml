# @package _global_
# Optuna (TPE) over the BC network's learning rate, lambda_rel and FCN width, minimising the
# validation loss; the data and the CAE are trained once and reused by every trial.
#   python run.py -m hparams_search=bc_optuna [hydra.sweeper.n_trials=30]
# To optimise closed-loop success instead (evaluation on tuning seeds, never the study's):
#   python run.py -m hparams_search=bc_optuna stage=null \
#       optimized_metric=eval.initial_pose.success_rate hydra.sweeper.direction=maximize \
#       eval.protocols=[initial_pose] eval.episodes=20
# The best parameters land in <sweep dir>/optimization_results.yaml.
defaults:
  - override /hydra/sweeper: optuna
  - override /hydra/sweeper/sampler: tpe

optimized_metric: bc.val_loss
stage: [collect, preprocess, train_cae, train_bc]
eval:
  seed: 7919      # a seed base apart from the study's (eval.seed=0): no tuning on its seeds

hydra:
  sweeper:
    direction: minimize
    study_name: bc_optuna
    storage: null
    n_trials: 20
    n_jobs: 1
    max_failure_rate: 0.5
    sampler:
      seed: 0
      n_startup_trials: 5
    params:
      policy.optimizer.lr: tag(log, interval(1e-4, 1e-2))
      policy.lambda_rel: tag(log, interval(0.1, 10.0))
      policy.head.hidden.0: choice(32, 64, 128, 256)
