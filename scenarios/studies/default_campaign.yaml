# A study of the default campaign (issue 18): twins whose kinematic errors, stiffness,
# camera and tracker noise and environment are drawn about the default twin's. Per twin the
# campaign's verdict is made twice: with the truth (are the bounds within tolerance of the
# true ones?) and without it, as on a real robot (the bounds against the tracker's); the
# study says how often the second matches the first.
# Keys, units and defaults: scenarios/README.md ("Study files").
base: ../default.yaml
twins: 20
seed: 1
jobs: [campaign]
vary:
  errors.joint_offsets_deg: {normal: [0, 0.1]}
  errors.link_d_errors_mm: {normal: [0, 0.5]}
  errors.link_a_errors_mm: {normal: [0, 0.5]}
  errors.docking.xyz_mm: {normal: [0, 1.0]}
  errors.docking.rpy_deg: {normal: [0, 0.1]}
  errors.extrinsics.xyz_mm: {normal: [0, 0.5]}
  errors.extrinsics.rpy_deg: {normal: [0, 0.05]}
  errors.stiffness_true: {uniform: [0.85, 1.2], times: errors.stiffness_nominal}
  camera_noise.read_sigma: {uniform: [0.5, 2.0]}
  camera_noise.shot_gain: {uniform: [0.02, 0.1]}
  tracker.translation_sigma_mm: {uniform: [0.05, 0.2], size: 0}
  environment.torso_yaw_deg: {uniform: [-20, 20]}
  environment.exposure_ms: {uniform: [20, 40]}
  environment.background: {choice: [none, semi-cluttered, cluttered]}
