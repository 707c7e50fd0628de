# @package _global_
# Shared by every entry point: where things go and how Hydra names its run directories.
seed: 0
data_seed: null    # the demos' seed (null: seed); set it to train several seeds on one demo set
init_seed: null    # the initial weights' seed alone (null: seed's draw); splits a seed's result between its initial
                   # weights and the rest of its training (batches, augmentation, selection); with
                   # selection.redraw every draw starts from these weights
sweep_name: null   # set by the sweeps: the tracking group
hydra:
  run:
    dir: ${paths.root}/outputs/${hydra:job.name}/${now:%Y-%m-%d}/${now:%H-%M-%S-%f}   # microseconds: two runs started in one second must not share a folder
  sweep:
    dir: ${paths.root}/multirun/${now:%Y-%m-%d}/${now:%H-%M-%S-%f}
    subdir: ${hydra:job.num}
  job:
    chdir: false
