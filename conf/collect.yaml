# spanexp-collect: record the scripted expert's demos for `task` in `situation`.
defaults:
  - common
  - paths: default
  - task: picking
  - situation: default
  - expert: default
  - _self_

n_workers: 1        # processes; 2 uses both cores here
preview: true       # write preview.png and preview.mp4 next to the dataset
dataset_dir: null   # null = the cache dir under paths.data_dir, named by a hash of the fields above
