# Every output lands under `root` (set SPANEXP_ROOT or paths.root=... to move it all).
root: ${oc.env:SPANEXP_ROOT,${spanexp_cwd:}}
data_dir: ${paths.root}/data          # collected demo datasets, shared by every job (cached)
cache_dir: ${paths.root}/runs         # trained checkpoints and evaluations, cached by config hash
results_dir: ${paths.root}/results    # aggregated tables and figures
