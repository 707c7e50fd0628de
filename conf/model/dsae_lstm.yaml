# DSAE + LSTM (Finn et al. 2016): conv 64 (7x7/2) -> 32 (5x5) -> 16 (5x5), 16 points, linear
# decoder to a 16x16 grayscale frame (our choice for 64x64 input), smoothness penalty.
# Two stages: the autoencoder for the first stage1_fraction of the epochs, then the LSTM on
# frozen points.
name: dsae_lstm
net:
  _target_: spanexp.models.dsae_lstm.DSAELSTM
  joint_dim: ${task.joint_dim}
  image_size: ${task.image_size}
  k: 16
  hidden: 50
  recon_size: 16
  smooth_weight: 1.0
  temperature: 1.0
  two_stage: true
stage1_fraction: 0.5
alpha: 0.0
image_weight: 1.0
joint_weight: 1.0
lr: 1.0e-3
ema_decay: ${oc.select:task.ema_decay,0.0}   # weight average for selection and model.ckpt (0 = off; task=pick_place: 0.995)
initial_state: learned    # (h0, c0) learnt (our choice; the paper is silent, EIPL starts from zeros: `zero`). From
                           # zeros every net mispredicted its first step (results/README.md, session 3)
chunk: 0
