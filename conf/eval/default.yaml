# Closed-loop evaluation protocol (paper Sec. V): 10 trials per position (per block/place
# combination for pick_place), placement noise from task.placement_noise, fixed seeds.
trials_per_position: 10
positions: ${task.positions}    # labels A..E or lateral offsets (m) from C
places: ${task.places}          # pick_place only
seed: 100000                    # evaluation seeds; selection and demos use others
input_mix: 1.0                  # p in p*measured + (1-p)*predicted joints fed back (1 = measured)
precision: auto                 # policy inference: bf16 autocast (0.8-1.2 ms/step with AMX/AVX512-BF16) or fp32;
                                # auto = bf16 on a CPU with bfloat16 units, else fp32 (1.6 ms/step against bf16's 10-12 ms
                                # on an AVX2-only CPU; results/README.md, session 25); and fp32 for nets trained in float32
                                # (as they were selected and their rows made; the checkpoint or its train.json says; session 50)
threads: 1                      # torch threads per rollout process
n_workers: auto                 # rollout processes; auto = cores / threads (here 2), 1 under threads=one or joblib
videos: true                    # one MP4 per block position with attention points, a Fig. 5 strip, LSTM PCA
ensemble: []                    # more checkpoints (files) whose next joint targets are averaged with ckpt_path's at every
                                # step, each net with its own LSTM state (our choice; the paper runs one net); [] = one net
ensemble_reduce: mean           # how a pool's next joint targets are combined, per joint: mean, or median (with three nets
                                # it follows the two nearest each other; results/README.md, session 49)
pool_seeds: []                  # spanexp-run: train this job's config at these seeds too and pool those nets with its own
                                # (eval.ensemble); three trainings pooled set more blocks on the sheet in pick-and-place
                                # (results/README.md, session 49); our choice, not the paper's. [] = one net
