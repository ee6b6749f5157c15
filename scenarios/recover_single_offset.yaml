# Recovery: one joint offset (joint 4, 0.5 deg), identified as seven offsets.
extends: recover_base.yaml

errors:
  joint_offsets_deg: [0, 0, 0, 0.5, 0, 0, 0]
