# Recovery: the true gear stiffness differs from the nominal (+10 %, -15 %, +15 %, -15 %,
# +20 %, -10 %, +12 %); identified with the offsets (which are zero here). The hand holds a
# payload of 0-10 kg per pose, 10 cm beyond the TCP along the fingers (a tool): without one
# the mismatch moves the TCP by 0.17 mm RMS, under the registration's spread, and the loads
# vary too little from pose to pose to tell compliance from offsets; at the TCP itself it
# hardly loads the wrist.
extends: recover_base.yaml

errors:
  stiffness_true: [22000, 17000, 13800, 10200, 7200, 4500, 5600]

verification:
  payload_kg: [0, 10]
  payload_offset_m: [0, 0, 0.1]

identification:
  parameters: [joint_offsets, stiffness, tcp]
