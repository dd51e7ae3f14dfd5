# The arm contact benchmark (Franka Panda): touches, presses and slides on a random scene per
# recording (the default task of morphgnn.sim.manipulator.ArmTask) for training; unseen scenes,
# harder presses, softer and slipperier surfaces, faster motions and all of these for test, measured
# by realistic encoders and motor currents (docs/simulation.md, "Benchmark suites").
# 30 training scenes: with 6, a network estimating the contact force learnt the training scenes
# and was hardly better than the mean force on unseen ones. Seeds 7-12 are the test recordings', so
# the training recordings after touch_6 take seeds 13-36.
# A simulated suite is a dataset spec (docs/datasets.md, "Dataset specs") with simulation
# parameters: 'simulation' at the top holds the default length and the defaults of
# morphgnn.sim.simulate, each recording's 'simulation' its own (docs/simulation.md, "Suites").
# Needs the robot catalogue plugin: pip install ./plugins/morphgnn-robots
name: panda-contact-bench
robot: panda
sensor_map: maps/arm_contact.yaml
reader: npz
history: 150
normalize: window
imu_frame: body
rate: 500.0
val_fraction: 0.15
description: >-
  Panda contact benchmark (MuJoCo, 500 Hz, realistic sensors): 30 train/val recordings of the
  touch task (touch, press 2-20 N, slide) on random scenes; 6 test recordings on unseen scenes,
  with unseen press forces (20-35 N), unseen surfaces (softer, friction 0.05-0.2), unseen speeds
  and all of these. Label: end-effector contact.
simulation:
  seconds: 60.0
  gait: touch
  sensors: realistic
recordings:
  - {name: touch_1, file: touch_1.npz, role: train,
     simulation: {seed: 1}}
  - {name: touch_2, file: touch_2.npz, role: train,
     simulation: {seed: 2}}
  - {name: touch_3, file: touch_3.npz, role: train,
     simulation: {seed: 3}}
  - {name: touch_4, file: touch_4.npz, role: train,
     simulation: {seed: 4}}
  - {name: touch_5, file: touch_5.npz, role: train,
     simulation: {seed: 5}}
  - {name: touch_6, file: touch_6.npz, role: train,
     simulation: {seed: 6}}
  - {name: touch_7, file: touch_7.npz, role: train,
     simulation: {seed: 13}}
  - {name: touch_8, file: touch_8.npz, role: train,
     simulation: {seed: 14}}
  - {name: touch_9, file: touch_9.npz, role: train,
     simulation: {seed: 15}}
  - {name: touch_10, file: touch_10.npz, role: train,
     simulation: {seed: 16}}
  - {name: touch_11, file: touch_11.npz, role: train,
     simulation: {seed: 17}}
  - {name: touch_12, file: touch_12.npz, role: train,
     simulation: {seed: 18}}
  - {name: touch_13, file: touch_13.npz, role: train,
     simulation: {seed: 19}}
  - {name: touch_14, file: touch_14.npz, role: train,
     simulation: {seed: 20}}
  - {name: touch_15, file: touch_15.npz, role: train,
     simulation: {seed: 21}}
  - {name: touch_16, file: touch_16.npz, role: train,
     simulation: {seed: 22}}
  - {name: touch_17, file: touch_17.npz, role: train,
     simulation: {seed: 23}}
  - {name: touch_18, file: touch_18.npz, role: train,
     simulation: {seed: 24}}
  - {name: touch_19, file: touch_19.npz, role: train,
     simulation: {seed: 25}}
  - {name: touch_20, file: touch_20.npz, role: train,
     simulation: {seed: 26}}
  - {name: touch_21, file: touch_21.npz, role: train,
     simulation: {seed: 27}}
  - {name: touch_22, file: touch_22.npz, role: train,
     simulation: {seed: 28}}
  - {name: touch_23, file: touch_23.npz, role: train,
     simulation: {seed: 29}}
  - {name: touch_24, file: touch_24.npz, role: train,
     simulation: {seed: 30}}
  - {name: touch_25, file: touch_25.npz, role: train,
     simulation: {seed: 31}}
  - {name: touch_26, file: touch_26.npz, role: train,
     simulation: {seed: 32}}
  - {name: touch_27, file: touch_27.npz, role: train,
     simulation: {seed: 33}}
  - {name: touch_28, file: touch_28.npz, role: train,
     simulation: {seed: 34}}
  - {name: touch_29, file: touch_29.npz, role: train,
     simulation: {seed: 35}}
  - {name: touch_30, file: touch_30.npz, role: train,
     simulation: {seed: 36}}
  - {name: scene_a, file: scene_a.npz, role: test, groups: [unseen_scene],
     simulation: {seed: 7}}
  - {name: scene_b, file: scene_b.npz, role: test, groups: [unseen_scene],
     simulation: {seed: 8}}
  - {name: press_hard, file: press_hard.npz, role: test, groups: [unseen_force],
     simulation: {seed: 9, controller: {force: [20.0, 35.0], max_force: 60.0}}}
  - {name: soft_slippery, file: soft_slippery.npz, role: test, groups: [unseen_surface],
     simulation: {seed: 10, controller: {stiffness: [0.04, 0.1], friction: [0.05, 0.2]}}}
  - {name: fast, file: fast.npz, role: test, groups: [unseen_speed],
     simulation: {seed: 11, controller: {approach_speed: [0.1, 0.2], slide_speed: [0.12, 0.25], speed: [0.5, 0.8]}}}
  - {name: all_unseen, file: all_unseen.npz, role: test, groups: [unseen_all],
     simulation: {seed: 12, controller: {force: [20.0, 35.0], max_force: 60.0, stiffness: [0.04, 0.1], friction: [0.05, 0.2], approach_speed: [0.1, 0.2], slide_speed: [0.12, 0.25], speed: [0.5, 0.8]}}}
