name: icub
kind: humanoid
summary: IIT iCub humanoid, reduced model (example-robot-data)
description: package://icub_description/robots/icub_reduced.urdf
base: base_link
feet: [l_foot_dh_frame, r_foot_dh_frame, l_hand_dh_frame, r_hand_dh_frame]
legs: [left_leg, right_leg, left_arm, right_arm]
sharing: branch
