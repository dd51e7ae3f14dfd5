# Linear regression of the end effector's 3-D contact force on the last sample
# (morphgnn.baselines.linear), trained by the normal loop. Inputs z-scored with the training
# rows' statistics; learning rate 1e-3; the Huber loss of MI-HGNN's force recipe
# (mihgnn_force.yaml).
base: base.yaml
name: bench/panda_contact/linear_force
head:
  name: force
  loss: huber
  delta: 10.0              # N
data:
  normalize: dataset
  options:
    sensor_map: standard_ee_force
model:
  name: last_step_linear
optim:
  lr: 1.0e-3
