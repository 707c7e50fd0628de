# Checkpoint selection by closed-loop success at the *taught* positions, with their own
# seeds (never untaught positions, never the evaluation seeds). Teacher-forced loss does
# not predict rollout success (DESIGN.md sec. 9). every_n_epochs: 0 turns it off.
every_n_epochs: 10
start_epoch: 20
trials_per_position: 2
seed: 50000
raw_rollouts: true      # with a weight average (model.ema_decay > 0, +model.average_from_epoch), also roll out the raw
                        # weights at every check (success_raw, selected_raw.ckpt): doubles selection's time once the
                        # average exists; false skips it. Not part of the training key.
redraw:                 # start over from a new draw when, at selection check `epoch`, the attention points miss one of
                        # `objects` (mean distance to the nearest point over the first 10 frames of the check's rollouts
                        # > max_px): every failed pick-and-place training had no point on the sheet (results/README.md,
                        # session 16). Our choice; off (no objects) = not part of the training key.
  objects: null         # null = the task's attention_objects for a model with a point loss (SPAN, alpha > 0) and none for
                        # the others, whose points need not sit on objects (session 53); a list names them for any model; [] = off
  max_px: 10.0
  epoch: 20
  until_epoch: ${oc.select:task.redraw_until_epoch,null}  # also check at every selection check after `epoch` up to this
                        # one (null = at `epoch` only): a draw can lose its block point later (picking, session 52); not in
                        # the key while null
  max_draws: 6          # the last draw is trained to the end whatever its points show; at seed 2 draws 0-4 all
                        # missed the sheet (session 16): 5 of the 8 draws seen so far missed it
