# 2D Softmax + LSTM (Levine et al. 2016). Our choices for 64x64 (the paper gives no sizes):
# valid 3x3 convs 3->32->32->16, 16 points, learned softmax temperature, LSTM 50. No image loss.
name: softmax_lstm
net:
  _target_: spanexp.models.softmax_lstm.SoftmaxLSTM
  joint_dim: ${task.joint_dim}
  image_size: ${task.image_size}
  k: 16
  hidden: 50
  channels: [32, 32]
  temperature: 1.0        # initial value; learned
alpha: 0.0                # no point loss in this model
image_weight: 0.0
joint_weight: 1.0
lr: 1.0e-3
ema_decay: ${oc.select:task.ema_decay,0.0}   # weight average for selection and model.ckpt (0 = off; task=pick_place: 0.995)
initial_state: learned    # (h0, c0) learnt (our choice; the paper is silent, EIPL starts from zeros: `zero`). From
                           # zeros every net mispredicted its first step (results/README.md, session 3)
chunk: 0
