# Recovery: the true gear stiffness differs from the nominal (+10 %, -15 %, +15 %, -15 %,
# +20 %, -10 %, +12 %); identified with the offsets (which are zero here). The hand holds a
# payload of 0-10 kg per pose on a bar 10 cm along the fingers and 20 cm out to the side in
# x and y (a tool): without one the mismatch moves the TCP by 0.17 mm RMS, under the
# registration's spread; at the TCP itself or straight along the fingers it hardly loads
# the wrist (joint 5 then saw torques spread by 5-8 Nm, and its stiffness came out 10-13 %
# off on seeds 42, 1, 2, with standard errors of 9 %).
#
# The fitted poses are designed (verification.pose_design): 30 of 300 candidate poses,
# chosen for the stiffness and offsets' standard errors in units of their tolerances; the
# 15 held-out poses stay random. Three stereo frames per pose: the designed poses carry much
# weight each, and averaging the frames' camera noise took the stiffness standard errors
# down by a third (seed 2: K5 +10.7 % -> +5.6 %, five frames +5.2 %).
extends: recover_base.yaml

errors:
  stiffness_true: [22000, 17000, 13800, 10200, 7200, 4500, 5600]

verification:
  payload_kg: [0, 10]
  payload_offset_m: [0.2, 0.2, 0.1]
  frames_per_pose: 3
  pose_design:
    candidates: 300

identification:
  parameters: [joint_offsets, stiffness, tcp]
