# `python run.py --help`: the stages, the config groups and their options, examples.
# (tests/test_help.py checks that every stage and every option of conf/ is listed here.)
app_name: tactile_lfd
header: |
  python run.py [-m] [group=option ...] [key=value ...]

  Learning a bimanual pinch grasp from TacTip tactile images (CAE + BC, the paper's
  method) in simulation or on recorded demonstrations. Defaults live in the dataclass
  schemas (tactile_lfd/config.py and each package's schema.py); conf/ holds the deltas.
footer: |
  A run writes results.json (and a report) in its Hydra run directory (outputs/runs/...).
  --cfg job prints the composed config; --hydra-help shows Hydra's own options.
template: |
  ${hydra.help.header}
  == Stages (stage=NAME or stage=[a,b]; default: the study, collect .. report) ==
    import      real recordings (ROS bags, videos + CSV) -> episodes (importer.src=PATH)
    preview     the reference roll-and-lift, recorded (frames and a video)
    collect     demonstrations and CAE trials recorded in simulation
    export      episodes -> a LeRobot v3 dataset or a robomimic HDF5 file (export.dst=PATH)
    preprocess  sync, filters, binary tactile images, SSIM -> processed datasets
    train_cae   the tactile autoencoder (encoder)
    train_bc    the behaviour-cloning network (fusion + policy head)
    dagger      beyond the paper: expert-relabelled roll-outs, BC retrained (dagger.rounds>0)
    evaluate    closed-loop trials in the sim task (eval.protocols)
    saliency    modality weights along closed-loop rollouts
    report      the run's results as report.html / report.md
  A stage runs with those it needs in one job (train_bc: preprocess, train_cae); a selection
  lacking one fails at once, naming a command that runs. Progress bars: collect.progress
  (also preprocess), eval.progress, preview.progress, saliency.progress (=false: none).

  == Config groups (group=option; default first) ==
    task            pinch_grasp, pinch_grasp_disturbance, pinch_grasp_regrasp
    task/uncertainty rig, none (the rig's per-episode errors; none: the nominal rig)
    tactile         tactip
    robot           floating, panda (two Franka Panda arms, Cartesian impedance)
    data            sim, recorded, lerobot (data.repo=PATH: a LeRobot v3 dataset)
    preprocess      cpu, paper
    importer        rosbag, video_csv
    demonstrator    scripted, random_contact, replay (demonstrator@collect.explorer: the CAE trials')
    encoder         cae, cae_small, cae_deep
    fusion          tile, flatten, proprio_only (each brings its policy head)
    policy          conv_fcn, fcn (valid pairs: conf/policy/combination/)
    trainer         cpu, default, gpu, ddp, debug
    logger          default (csv + wandb), csv, tensorboard, wandb, many
    eval            default
    saliency        default
    variant         proposed, flatten, frozen_tactile, proprio_only, demos_1, demos_2,
                    demos_10, demos_20, replay, mean_replay
    experiment      quick, paper, smoke, comparison (a multirun: -m)
    hparams_search  bc_optuna (a multirun: -m)
    hydra/launcher  basic, joblib, submitit_local, submitit_slurm

  == Examples ==
    python run.py stage=preview task=pinch_grasp_disturbance
    python run.py -m fusion=tile,flatten seed=0,1,2
    python run.py experiment=paper trainer=cpu

  Any key can be overridden (tactile.width=256, eval.episodes=10); a misspelt key, a wrong
  type or an unknown option or enum value fails at compose time (an unknown stage or
  policy.monitor when the job starts), listing the valid ones.

  ${hydra.help.footer}
