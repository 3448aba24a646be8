# A SLURM cluster through submitit: one job per sweep point, one GPU each. Put the sweep dir on shared
# storage (hydra.sweep.dir=/shared/...). With auto_resume=true a requeued (preempted) job continues from
# the checkpoints in its job dir instead of starting over:
#   warpevo-train -m hydra/launcher=slurm hydra.launcher.partition=gpu auto_resume=true device=per_job \
#     hydra.sweep.dir=/shared/warpevo/sweep strategy=per_behaviour,paired seed=1,2,3
defaults:
  - submitit_slurm
timeout_min: 720
nodes: 1
tasks_per_node: 1
gpus_per_node: 1
cpus_per_task: 8
mem_gb: 32
max_num_timeout: 5
