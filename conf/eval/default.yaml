# Closed-loop evaluation protocol (paper Sec. V): 10 trials per position (per block/place
# combination for pick_place), placement noise from task.placement_noise, fixed seeds.
trials_per_position: 10
positions: ${task.positions}    # labels A..E or lateral offsets (m) from C
places: ${task.places}          # pick_place only
seed: 100000                    # evaluation seeds; selection and demos use others
input_mix: 1.0                  # p in p*measured + (1-p)*predicted joints fed back (1 = measured)
precision: bf16                 # policy inference: bf16 autocast (1.7 ms/step) or fp32
threads: 1                      # torch threads per rollout process
n_workers: auto                 # rollout processes; auto = cores / threads (here 2), 1 under threads=one or joblib
videos: true                    # one MP4 per block position with attention points, a Fig. 5 strip, LSTM PCA
