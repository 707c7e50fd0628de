# Lightning Trainer settings (CPU).
max_epochs: ${oc.select:task.max_epochs,150}   # our choice for the 2-core budget (a task may set its own: pick_place 300);
                                                # session 1's 300-epoch Table II run generalised worse (results/README.md)
precision: auto           # bf16-mixed (bfloat16 autocast) on a CPU with AMX-BF16 or AVX512-BF16, else 32-true: without
                          # those units bfloat16 is emulated and a training pass runs ~10x slower than float32 (AMD EPYC,
                          # AVX2 only; results/README.md, session 25). Or set bf16-mixed / 32-true (Lightning's names).
gradient_clip_val: 1.0
log_every_n_steps: 1
check_val_every_n_epoch: 10
enable_progress_bar: true
deterministic: false
threads: 2                # torch intra-op threads for this job
keep_every_n_epochs: 0    # also keep checkpoints/epoch_NNN.ckpt every n epochs (last.ckpt as it was then), to evaluate a
                          # training along the way; 0 = off. Not part of the training key: a cached training comes back as it was
