name: laikago
kind: quadruped
summary: Unitree Laikago (example-robot-data)
description: package://laikago_description/urdf/laikago.urdf
base: trunk
feet: [FR_foot, FL_foot, RR_foot, RL_foot]
legs: [FR, FL, RR, RL]
sharing: paper
