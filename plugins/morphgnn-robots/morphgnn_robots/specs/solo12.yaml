name: solo12
kind: quadruped
summary: ODRI Solo-12 (example-robot-data)
description: package://solo_description/robots/solo12.urdf
base: base_link
feet: [FL_FOOT, FR_FOOT, HL_FOOT, HR_FOOT]
legs: [FL, FR, HL, HR]
sharing: paper
