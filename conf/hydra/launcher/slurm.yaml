# A Slurm cluster through submitit. Set partition/account for your site, e.g.
#   hydra.launcher.partition=gpu hydra.launcher.additional_parameters.account=myproj
defaults:
  - submitit_slurm
timeout_min: 240
cpus_per_task: 4
mem_gb: 16
tasks_per_node: 1
nodes: 1
partition: null
setup:
  - export MUJOCO_GL=egl
