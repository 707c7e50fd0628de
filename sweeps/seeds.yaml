# Table I's SPAN row over three training seeds (each seed: other demos, other initial weights,
# other selection rollouts; the evaluation trials are the same). One training is one draw of
# which untaught gap it bridges (results/README.md); this puts a spread on the row.
#   spanexp-run -cd sweeps -cn seeds
# Jobs: 3 (seed 0 is Table I's SPAN training; 2 new trainings of ~12 min each).
defaults:
  - /run
  - /sweep_base
  - _self_
sweep_name: seeds
hydra:
  sweeper:
    params:
      seed: 0,1,2
