# SPAN (the paper). Sizes follow the paper / EIPL's SARNN: encoders 3->16->32->k (3x3, valid),
# k attention points from the task (5 picking, 8 pick-and-place), LSTM 50. Heatmap exp(-d^2 / heatmap_size) with d in image units.
name: span
net:
  _target_: spanexp.models.span.SPAN
  joint_dim: ${task.joint_dim}
  image_size: ${task.image_size}
  k: ${task.attention_points}   # 5 for picking, 8 for pick_place (conf/task/)
  hidden: 50
  channels: [16, 32]
  temperature: 1.0e-4     # sharp spatial softmax (the paper's 2D Softmax)
  heatmap_size: 0.1
alpha: ${alpha.value}     # weight of g_f (Eq. 1); override with model.alpha=<float>
alpha_warmup_epochs: 0    # ramp alpha from 0 over this many epochs (0 = off)
image_weight: 1.0
joint_weight: 1.0
lr: 1.0e-3
ema_decay: ${oc.select:task.ema_decay,0.0}   # weight average for selection and model.ckpt (0 = off; task=pick_place: 0.995)
initial_state: learned    # (h0, c0) learnt (our choice; the paper is silent, EIPL starts from zeros: `zero`). From
                           # zeros every net mispredicted its first step (results/README.md, session 3)
chunk: 100                 # frames per encoder/decoder call in training (0 = all frames of the batch)
