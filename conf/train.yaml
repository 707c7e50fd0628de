# spanexp-train: fit `model` on the demos of `task` / `situation` (collected first if missing).
defaults:
  - collect
  - situation@train_situation: default   # the demos are recorded here
  - model: span
  - alpha: paper
  - trainer: default
  - logger: csv
  - data: default
  - augmentation: default   # none | light | default (the recipe: see the file)
  - selection: default
  - threads: null        # threads=one for two jobs at once on 2 cores
  - _self_

run_dir: null     # null = cached under paths.cache_dir/train, named by a hash of what sets the weights
init_ckpt: null   # a model.ckpt to start from instead of random weights (fine-tuning on other demos; the same model
                  # and sizes; its joint bounds are kept); in the training key by its sha256
