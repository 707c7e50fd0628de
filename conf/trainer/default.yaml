# Lightning Trainer settings (CPU). precision: "bf16-mixed" autocasts to bfloat16 on CPU.
max_epochs: ${oc.select:task.max_epochs,150}   # our choice for the 2-core budget (a task may set its own: pick_place 300);
                                                # session 1's 300-epoch Table II run generalised worse (results/README.md)
precision: bf16-mixed
gradient_clip_val: 1.0
log_every_n_steps: 1
check_val_every_n_epoch: 10
enable_progress_bar: true
deterministic: false
threads: 2                # torch intra-op threads for this job
