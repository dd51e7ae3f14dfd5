name: go2
kind: quadruped
summary: Unitree Go2 (example-robot-data)
description: package://go2_description/urdf/go2.urdf
base: base
feet: [FL_foot, FR_foot, RL_foot, RR_foot]
legs: [FL, FR, RL, RR]
sharing: paper
