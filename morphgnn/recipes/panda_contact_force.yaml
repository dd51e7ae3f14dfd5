# End-effector contact force of a Franka Panda: `morphgnn fit panda_contact_force`.
# An MI-HGNN estimates the 3-D force (world frame, N) the scene exerts on the arm's end
# effector from its joint angles, velocities and torques and the end effector's kinematics; the
# test metrics are the RMSE per axis and of the magnitude and the angle error of the force's
# direction (over forces above head.angle_threshold), next to the trivial predictor's (the
# mean force). Data: the arm contact benchmark suite of morphgnn.sim (touch, press and slide
# on surfaces of random pose and stiffness), simulated with MuJoCo on the first run and cached
# under data.root; its recordings carry `contact` and `contact_force` (<ee>.x/.y/.z) per end
# effector, read by the sensor map standard_ee_force.
name: panda_contact_force
seed: 0
robot: panda
dataset: folder
data:
  root: ${oc.env:MORPHGNN_CACHE,'~/.cache/morphgnn'}/sim    # the suite goes to <root>/<suite>
  simulate:
    suite: panda-contact-bench
  options:
    sensor_map: standard_ee_force   # the suite's own map labels contact only
  history: 50
  normalize: dataset        # a steady press is a level of the joint torques: keep it
  batch_size: 64
  eval_batch_size: 256
model:
  name: mihgnn
  hidden_channels: 64
  num_layers: 4
head:
  name: force
  angle_threshold: 1.0     # N: the direction of a weaker force is not scored
  loss: huber              # impact spikes of stiff surfaces do not drive the training
  delta: 10.0              # N (docs/arms.md, "Loss")
optim:
  lr: 1.0e-3
early_stopping:
  patience: 3
trainer:
  max_epochs: 20
  accelerator: cpu
  log_every_n_steps: 10
