name: b1
kind: quadruped
summary: Unitree B1 (example-robot-data)
description: package://b1_description/urdf/b1.urdf
base: base
feet: [FR_foot, FL_foot, RR_foot, RL_foot]
legs: [FR, FL, RR, RL]
sharing: paper
