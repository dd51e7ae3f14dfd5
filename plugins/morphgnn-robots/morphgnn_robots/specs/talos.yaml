name: talos
kind: humanoid
summary: PAL Talos humanoid, reduced model (example-robot-data)
description: package://talos_data/robots/talos_reduced.urdf
base: base_link
feet: [left_sole_link, right_sole_link, gripper_left_base_link, gripper_right_base_link]
legs: [left_leg, right_leg, left_arm, right_arm]
sharing: branch
