name: go1
kind: quadruped
summary: Unitree Go1 (example-robot-data)
description: package://go1_description/urdf/go1.urdf
base: base
feet: [FR_foot, FL_foot, RR_foot, RL_foot]
legs: [FR, FL, RR, RL]
sharing: paper
