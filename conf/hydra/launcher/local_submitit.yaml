# submitit on this machine (no cluster needed): each job a separate process.
defaults:
  - submitit_local
timeout_min: 240
cpus_per_task: 1
gpus_per_node: 0
tasks_per_node: 1
nodes: 1
