# A study of joint offset recovery (issue 18): twins of recover_all_offsets.yaml, each with
# its own seed and its own offsets (normal, 0.5 deg), and each twin's tracker log (joint
# angles and both targets at 200 random configurations) identified with the standard ladder.
base: ../recover_all_offsets.yaml
twins: 20
seed: 1
jobs: [campaign, recover, identify]
identify:
  samples: 200
vary:
  errors.joint_offsets_deg: {normal: [0, 0.5]}
