# The tests' small study: 4 twins of the default twin on 4 poses each, with everything a
# study can vary drawn once, and recover and identify run (the MPI and resume tests).
base: ../default.yaml
twins: 4
seed: 7
poses: 4
jobs: [campaign, recover, identify]
identify:
  samples: 40
  frames: 2
vary:
  errors.joint_offsets_deg: {normal: [0, 0.1]}
  errors.docking.xyz_mm: {normal: [0, 1.0]}
  errors.stiffness_true: {uniform: [0.85, 1.2], times: errors.stiffness_nominal}
  camera_noise.read_sigma: {uniform: [0.5, 2.0]}
  environment.torso_yaw_deg: {uniform: [-10, 10]}
  environment.background: {choice: [none, semi-cluttered]}
