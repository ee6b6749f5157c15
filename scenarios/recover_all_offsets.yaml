# Recovery: offsets of 0.1-1 deg on all seven joints.
extends: recover_base.yaml

errors:
  joint_offsets_deg: [0.3, -0.1, 0.6, 1.0, -0.4, 0.2, -0.8]
