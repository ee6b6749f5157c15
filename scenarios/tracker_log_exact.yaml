# The default twin with no sensor noise at all (joint angles, torques, tracker): a
# `twinbench tracker-log` of it must be explained exactly, every injected error recovered
# to 1e-6 by `twinbench identify` (tests/tools/identify_cli_test.cpp).
extends: default.yaml

sensor_noise:
  motor_angle_sigma_deg: 0
  torque_sigma_nm: 0

tracker:
  translation_sigma_mm: 0
  rotation_sigma_deg: 0
