# One SLURM job per Hydra job (hydra-submitit-launcher), sized for one job of the study at
# the paper's scale: 1 GPU, 8 cores (evaluation workers), 32 GB, 3 h. Pick the queue:
#   python run.py -m experiment=comparison hydra/launcher=submitit_slurm \
#       hydra.launcher.partition=gpu hydra.launcher.account=mylab
# Jobs share data and the CAE through data.cache_dir (file locks): put data.root on a file
# system every node sees. Schema: hydra_plugins.hydra_submitit_launcher.config.SlurmQueueConf.
_target_: hydra_plugins.hydra_submitit_launcher.submitit_launcher.SlurmLauncher
submitit_folder: ${hydra.sweep.dir}/.submitit/%j
timeout_min: 180
cpus_per_task: 8
gpus_per_node: 1
tasks_per_node: 1
mem_gb: 32
nodes: 1
name: ${hydra.job.name}
stderr_to_stdout: false
partition: null
qos: null
comment: null
constraint: null
exclude: null
gres: null
cpus_per_gpu: null
gpus_per_task: null
mem_per_gpu: null
mem_per_cpu: null
account: null
signal_delay_s: 120
max_num_timeout: 2        # requeue a job preempted or out of time; stages resume from cache
additional_parameters: {}
array_parallelism: 32
setup: null
