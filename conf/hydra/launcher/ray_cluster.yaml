# A Ray cluster (pip install -e ".[ray]"); ray.init(address=...) from hydra.launcher.ray.init.address.
defaults:
  - ray
ray:
  init:
    address: null
  remote:
    num_cpus: 1
