# Identification of the Panda (models/robots/panda.urdf) from a tracker that sees a 6-D
# target on the flange and a marker on the elbow (link 4). No log of its own: write one
# with `twinbench synth-log scenarios/identify/panda.yaml` (a log with known errors and
# its identify.yaml), or give a recorded one with --log.
urdf: ../../models/robots/panda.urdf
frames:
  - name: flange_target
    link: flange
    type: pose
    offset: {xyz_mm: [0, 40, 60], rpy_deg: [0, 0, 45]}
  - name: elbow_marker
    link: link4
    type: point
    offset: {xyz_mm: [40, 40, 0]}
# The tracker's frame in the robot's base frame, as measured by hand; `auto` starts from
# the data instead.
base_guess: {xyz_mm: [1500, 200, 300], rpy_deg: [0, 0, 170]}
noise: {sigma_mm: 0.2, sigma_deg: 0.1}
# Compliance on the gravity load of the URDF's inertials, with a 3 kg tool on the flange.
loads:
  torques: gravity
  payload: {link: flange, mass_kg: 3, com_mm: [0, 0, 80]}
# The standard ladder, written out: base and frames; + joint offsets; + the modified DH
# geometry; + joint compliance.
ladder:
  - {name: base and frames, add: [base, frames]}
  - {name: + joint offsets, add: [joint_offsets]}
  - {name: + DH geometry, add: [dh]}
  - {name: + compliance, add: [compliance]}
cross_validation: {folds: 5, seed: 1}
