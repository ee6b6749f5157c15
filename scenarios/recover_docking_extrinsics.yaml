# Recovery: docking (arm base in the torso) and camera extrinsics (sensor in the head)
# errors. With a fixed head the two are one rigid transform; the head turns +/- 25 deg pan
# and +/- 12 deg tilt per pose so that they separate.
extends: recover_base.yaml

errors:
  docking:
    xyz_mm: [1.0, -0.8, 0.6]
    rpy_deg: [0.1, -0.08, 0.12]
  extrinsics:
    xyz_mm: [0.5, -0.4, 0.3]
    rpy_deg: [0.05, -0.04, 0.05]

verification:
  head_range_deg: [25, 12]

identification:
  parameters: [docking, extrinsics, tcp]
