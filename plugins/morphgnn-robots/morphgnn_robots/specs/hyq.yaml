name: hyq
kind: quadruped
summary: IIT HyQ (example-robot-data)
description: package://hyq_description/robots/hyq_no_sensors.urdf
base: base_link
feet: [lf_foot, rf_foot, lh_foot, rh_foot]
legs: [LF, RF, LH, RH]
sharing: paper
