# Alpha ablation: picking, SPAN, alpha in {0, 0.1, 1, 10}. The paper's claim: g_f stabilises
# the attention points. Measured: success, point-to-object distance (px) and jitter (px).
#   spanexp-run -cd sweeps -cn alpha
# Jobs: 4 (4 trainings; alpha=1 is shared with table1's span job).
# Time on 2 cores: 37 min 22 s measured after table1 (3 new SPAN trainings of 11-13 min; session 4).
defaults:
  - /run
  - /sweep_base
  - _self_
sweep_name: alpha
hydra:
  sweeper:
    params:
      alpha: zero,low,paper,high
