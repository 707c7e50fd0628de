# Checkpoint selection by closed-loop success at the *taught* positions, with their own
# seeds (never untaught positions, never the evaluation seeds). Teacher-forced loss does
# not predict rollout success (DESIGN.md sec. 9). every_n_epochs: 0 turns it off.
every_n_epochs: 10
start_epoch: 20
trials_per_position: 2
seed: 50000
raw_rollouts: true      # with model.ema_decay > 0, also roll out the raw weights at every check (success_raw,
                        # selected_raw.ckpt): doubles selection's time; false skips it. Not part of the training key.
