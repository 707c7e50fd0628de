every_n_epochs: 0
start_epoch: 0
trials_per_position: 0
seed: 50000
raw_rollouts: false
