# The base of the recovery scenarios (`twinbench recover`): the default twin with no
# injected error at all; each recover_*.yaml injects one kind and identifies it. The hand
# model is the default scenario's (the hand is the same).
extends: default.yaml

errors:
  joint_offsets_deg: [0, 0, 0, 0, 0, 0, 0]
  link_d_errors_mm: [0, 0, 0, 0, 0, 0, 0]
  link_a_errors_mm: [0, 0, 0, 0, 0, 0, 0]
  docking:
    xyz_mm: [0, 0, 0]
    rpy_deg: [0, 0, 0]
  extrinsics:
    xyz_mm: [0, 0, 0]
    rpy_deg: [0, 0, 0]
  stiffness_nominal: [20000, 20000, 12000, 12000, 6000, 5000, 5000]
  stiffness_true: [20000, 20000, 12000, 12000, 6000, 5000, 5000]
  lateral_stiffness: [0, 0, 0, 0, 0, 0, 0]

# Registered to the hand's design geometry (the model's folder holds it): the built model's
# own shape errors and the matchers' pixel locking put systematic, view-dependent errors
# into the registered TCPs that the joint offsets took up (joint 1 -0.013 to -0.030 deg,
# joint 5 up to 0.05 deg off over seeds 42, 1, 2); with the design target and sub-pixel
# refinement every offset came within 0.02 deg and the held-out error fell from 0.16-0.23
# to 0.02-0.03 mm. The stereo is the default's (window sub-pixel refinement, 5x5): until
# issue 19 these scenarios used the coupled refinement on 11x11 windows
# (`subpixel_method: coupled`, `subpixel_radius_px: 5`, `subpixel_iterations: 3`).
#
# The windows follow the hand's curvature (`quadric`: a plane pass of 2 steps, then up to 3
# steps with each window on the quadric of the refined disparities): fitted by its tangent
# plane, a window on the convex hand put its centre too far, and the registered TCPs were
# -0.041 mm off along z on average (now +0.006). RMS per TCP axis on these 45 poses
# 0.012 / 0.040 / 0.089 mm, 0.052 / 0.017 / 0.026 deg with `window` -> 0.009 / 0.038 /
# 0.077 mm, 0.045 / 0.014 / 0.019 deg. Not in default.yaml: there the hand model is built
# from the same stereo, and with the quadric its view selection (Alg. 7) kept the far
# side's views (60-140 deg about the TCP z instead of -20-50), whose origin fit was
# 0.171 mm / 0.194 deg off instead of 0.087 mm / 0.072 deg: the default campaign's median
# registration error went 0.106 -> 0.435 mm.
#
# Mixed pixels at the silhouette dropped (`discontinuity_jump_px: 1`, radius 1): in the band
# 4 px wide along the silhouette the refined disparities are 0.09 px too small on average
# (~0.5 mm too far; +0.0015 px inside it; stereo_test). On these poses at seeds 42, 7, 3
# and 11, 17 of the 24 RMS figures per TCP axis fell, 4 stayed and 3 rose (two by 0.001 mm,
# rot x of seed 11 by 0.006 deg), registrations 1 mm or more off (seed 7: 1, seed 3: 2, with
# or without) left out; seed 42: 0.009 / 0.038 / 0.077 mm, 0.045 / 0.014 / 0.019 deg ->
# 0.008 / 0.038 / 0.074 mm, 0.042 / 0.014 / 0.018 deg. Radius 2 or a jump of 2 px were
# better on seed 42 and worse on seed 7; radius 4 or a jump of 0.5 px were worse.
perception:
  stereo:
    subpixel_method: quadric
    subpixel_iterations: 3
    discontinuity_jump_px: 1
    discontinuity_radius_px: 1

# 45 poses: every third is held out, so 30 are fitted.
verification:
  poses: 45
  model_from: default.yaml
  target: design

# The TCP-frame correction (tcp) absorbs the hand model's origin error, which the
# registration carries into every pose; it is not judged (no truth).
identification:
  parameters: [joint_offsets, tcp]
  source: registration
  held_out_every: 3
