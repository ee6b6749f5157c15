# Recovery: lateral compliance (each link bends about its joint frame's x and y), which the
# DH model cannot express. Least squares lets the chosen parameters take up the part of it
# that they can mimic, so the bench must say so: fitted to the true TCPs, the parameters
# leave a residual above identification.max_unexplained_mm / _deg, reported as unexplained,
# and no estimate is taken as a recovered value (expect: unexplained).
extends: recover_base.yaml

errors:
  lateral_stiffness: [20000, 20000, 12000, 12000, 6000, 5000, 5000]

identification:
  parameters: [joint_offsets, stiffness, tcp]
  expect: unexplained
