# The dual-arm torso (models/robots/dual_arm_torso.urdf): a yaw and two pitch joints, a
# passive third pitch coupled as q4 = -(q2 + q3) (two coaxial mimic joints), a pan-tilt
# head and two Panda arms. The tracker sees a 6-D target on each flange and one on the
# head; the torso's and both arms' joints are identified together.
urdf: ../../models/robots/dual_arm_torso.urdf
frames:
  - name: left_target
    link: left_flange
    type: pose
    offset: {xyz_mm: [0, 40, 60], rpy_deg: [0, 0, 45]}
  - name: right_target
    link: right_flange
    type: pose
    offset: {xyz_mm: [0, -40, 60], rpy_deg: [0, 0, -45]}
  - name: head_target
    link: head_link2
    type: pose
    offset: {xyz_mm: [0, -100, 0], rpy_deg: [90, 0, 0]}
base_guess: auto
noise: {sigma_mm: 0.2, sigma_deg: 0.1}
loads: {torques: gravity}
ladder:
  - {name: base and frames, add: [base, frames]}
  - {name: + joint offsets, add: [joint_offsets]}
  - name: + geometry
    add: [dh, {group: origins, joints: [neck_fixed, left_mount_fixed, right_mount_fixed]}]
  - {name: + compliance, add: [compliance]}
cross_validation: {folds: 5, seed: 1}
