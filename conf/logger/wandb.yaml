# Offline by default: runs land under the job directory; push them later with
#   wandb sync <dir>/wandb/offline-run-*
kind: wandb
project: spanexp
offline: true
entity: null
