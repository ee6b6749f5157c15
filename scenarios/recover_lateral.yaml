# Recovery: lateral compliance (each link bends about its joint frame's x and y), which the
# DH model cannot express. The offsets and stiffness must stay at their true values (zero
# error, nominal stiffness) and the rest must show as unexplained residual.
extends: recover_base.yaml

errors:
  lateral_stiffness: [20000, 20000, 12000, 12000, 6000, 5000, 5000]

identification:
  parameters: [joint_offsets, stiffness, tcp]
