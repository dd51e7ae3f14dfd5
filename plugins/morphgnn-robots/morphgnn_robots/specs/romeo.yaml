name: romeo
kind: humanoid
summary: Aldebaran Romeo humanoid, small model (example-robot-data)
description: package://romeo_description/urdf/romeo_small.urdf
base: base_link
feet: [l_sole, r_sole, l_gripper, r_gripper]
legs: [left_leg, right_leg, left_arm, right_arm]
sharing: branch
