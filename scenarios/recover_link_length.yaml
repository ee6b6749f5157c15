# Recovery: joint 3's link 5 mm longer (DH d_3) than the nominal URDF says, identified as
# seven offsets and a TCP correction: a geometry error they cannot express (the adequacy
# check reports it unexplained). The dataset test replays its recording with the robot's
# true URDF as the dataset's robot, under which the error is gone.
extends: recover_base.yaml

errors:
  link_d_errors_mm: [0, 0, 5, 0, 0, 0, 0]

identification:
  expect: unexplained
