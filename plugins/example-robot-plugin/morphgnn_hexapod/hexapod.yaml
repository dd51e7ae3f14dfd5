name: hexapod
kind: hexapod
summary: Example plugin robot, six 3-DoF legs (morphgnn-hexapod)
description: description/hexapod.urdf.xacro
base: body
feet: [L1_foot, L2_foot, L3_foot, R1_foot, R2_foot, R3_foot]
legs: [L1, L2, L3, R1, R2, R3]
sharing: branch
