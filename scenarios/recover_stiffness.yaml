# Recovery: the true gear stiffness differs from the nominal (+10 %, -15 %, +15 %, -15 %,
# +20 %, -10 %, +12 %); identified with the offsets (which are zero here).
extends: recover_base.yaml

errors:
  stiffness_true: [22000, 17000, 13800, 10200, 7200, 4500, 5600]

identification:
  parameters: [joint_offsets, stiffness, tcp]
