# MRAE (Ito et al. 2020 / Yang et al. 2016): CAE latent (16) + joints -> LSTM 50 -> next joints
# and next image. Conv 3->16->32->64 (4x4, stride 2, pad 1) for 64x64: our choice.
name: mrae
net:
  _target_: spanexp.models.mrae.MRAE
  joint_dim: ${task.joint_dim}
  image_size: ${task.image_size}
  latent: 16
  hidden: 50
alpha: 0.0
image_weight: 1.0
joint_weight: 1.0
lr: 1.0e-3
ema_decay: ${oc.select:task.ema_decay,0.0}   # weight average for selection and model.ckpt (0 = off; task=pick_place: 0.995)
initial_state: learned    # (h0, c0) learnt (our choice; the paper is silent, EIPL starts from zeros: `zero`). From
                           # zeros every net mispredicted its first step (results/README.md, session 3)
chunk: 0
