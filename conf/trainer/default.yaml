# Lightning Trainer settings (CPU). precision: "bf16-mixed" autocasts to bfloat16 on CPU.
max_epochs: 300
precision: bf16-mixed
gradient_clip_val: 1.0
log_every_n_steps: 1
check_val_every_n_epoch: 10
enable_progress_bar: true
deterministic: false
threads: 2                # torch intra-op threads for this job
