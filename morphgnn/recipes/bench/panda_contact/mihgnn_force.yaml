# MI-HGNN at the paper's size (h = 128, L = 8) estimating the end effector's 3-D contact force
# (world frame, N): the force head on the inputs of the contact models (sensor map
# standard_ee_force: those of arm_contact, labels contact_force x, y, z). Two settings differ
# from the contact models': the inputs are normalised over the dataset, not per window (a steady
# press shows in the level of the joint torques, which a per-window z-score removes), and the
# loss is the Huber loss of the error vector (docs/arms.md, "Loss": the impact spikes of stiff
# surfaces, which no sensor history predicts, would otherwise drive the training).
base: base.yaml
name: bench/panda_contact/mihgnn_force
head:
  name: force
  loss: huber
  delta: 10.0              # N
data:
  normalize: dataset
  options:
    sensor_map: standard_ee_force
model:
  name: mihgnn
  hidden_channels: 128
  num_layers: 8
