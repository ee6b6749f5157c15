# The Panda seen by two markers only (positions, no orientation): on the flange and on the
# elbow. The benchmark's problem (`twinbench bench identify`: 500 samples, 4 rungs, 5
# folds).
urdf: ../../models/robots/panda.urdf
frames:
  - name: flange_marker
    link: flange
    type: point
    offset: {xyz_mm: [30, 40, 60]}
  - name: elbow_marker
    link: link4
    type: point
    offset: {xyz_mm: [40, 40, 0]}
base_guess: {xyz_mm: [1500, 200, 300], rpy_deg: [0, 0, 170]}
noise: {sigma_mm: 0.2}
loads:
  torques: gravity
  payload: {link: flange, mass_kg: 3, com_mm: [0, 0, 80]}
cross_validation: {folds: 5, seed: 1}
