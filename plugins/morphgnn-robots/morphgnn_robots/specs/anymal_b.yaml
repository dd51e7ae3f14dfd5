name: anymal_b
kind: quadruped
summary: ANYbotics ANYmal B (example-robot-data)
description: package://anymal_b_simple_description/robots/anymal.urdf
base: base
feet: [LF_FOOT, RF_FOOT, LH_FOOT, RH_FOOT]
legs: [LF, RF, LH, RH]
sharing: paper
