# spanexp-eval: roll a checkpoint (or policy=expert / hold) out closed loop in task/situation.
defaults:
  - train
  - eval: default
  - _self_

policy: model      # model | expert | hold
ckpt_path: null    # null = the cached checkpoint of this config (trained first if missing)
eval_dir: null     # null = cached under paths.cache_dir/eval, named by a hash
