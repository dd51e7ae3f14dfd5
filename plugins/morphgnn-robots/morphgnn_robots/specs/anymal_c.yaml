name: anymal_c
kind: quadruped
summary: ANYbotics ANYmal C, 65 fixed joints as shipped (example-robot-data)
description: package://anymal_c_simple_description/urdf/anymal.urdf
base: base
feet: [LF_FOOT, RF_FOOT, LH_FOOT, RH_FOOT]
legs: [LF, RF, LH, RH]
sharing: paper
