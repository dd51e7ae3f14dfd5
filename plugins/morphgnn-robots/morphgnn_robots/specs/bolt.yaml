name: bolt
kind: biped
summary: ODRI Bolt biped (example-robot-data)
description: package://bolt_description/robots/bolt.urdf
base: base_link
feet: [FL_FOOT, FR_FOOT]
legs: [L, R]
sharing: paper
