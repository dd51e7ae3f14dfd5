# Arm contact detection (Franka Panda, from the robot catalogue plugin: pip install
# ./plugins/morphgnn-robots): the settings of the paper's contact experiment (history 150,
# per-window normalisation, batch 30, Adam lr 1e-4, early stopping patience 10) on the simulated
# benchmark panda-contact-bench (sensor map arm_contact: q, qd, tau; the end-effector's
# forward-kinematics position and velocity).
robot: panda
sharing: paper
dataset: folder
data:
  root: ${oc.env:MORPHGNN_CACHE,'~/.cache/morphgnn'}/sim
  simulate:
    suite: panda-contact-bench
  history: 150
  normalize: window
  batch_size: 30
  eval_batch_size: 512
  options:
    stride: 30             # every 30th window (60 ms at 500 Hz) of every split
head: contact
optim:
  name: adam
  lr: 1.0e-4
early_stopping:
  monitor: val/loss
  patience: 10
trainer:
  max_epochs: 25           # epoch cap
  accelerator: cpu
  enable_progress_bar: false
loggers: []
